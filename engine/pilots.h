#pragma once
// Pilots produce the operator's stick commands (interfaces.md section 3): a velocity in the
// vehicle's heading frame (forward, left, up) and a yaw rate. Built-in kinds: timeline
// (raw stick inputs), waypoints (blind to obstacles), and operator (a human-like model).

#include "engine/controller.h"
#include "engine/override.h"
#include "engine/world.h"
#include "safety/supervisor.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace skystop {

/// A stick command in the heading frame: m/s and rad/s.
struct StickCommand {
  double forward = 0.0;
  double left = 0.0;
  double up = 0.0;
  double yaw_rate = 0.0;
};

/// Turns a heading-frame stick command into the world-frame velocity command.
safety::VelocityCommand ToWorld(const StickCommand& cmd, double yaw);

/// What a pilot may look at: the true vehicle state and arena (a human sees the screen), and
/// whether the safety module has taken over.
struct PilotView {
  double t = 0.0;
  BodyState body;
  double yaw = 0.0;
  const World* world = nullptr;
  const WorldIndex* index = nullptr;
  safety::SupervisorState safety_state = safety::SupervisorState::kMonitoring;
};

/// A source of stick commands, stepped at the control rate.
class Pilot {
 public:
  virtual ~Pilot() = default;
  /// "timeline", "waypoints", "operator", or the file's type.
  virtual std::string Kind() const = 0;
  virtual StickCommand Command(const PilotView& view) = 0;
};

/// Resolves a built-in name ("operator", "timeline"... see pilots.cpp) or loads a pilot file.
/// `seed` drives the operator model's per-trial variation and noise. Throws InputError.
/// `overrides`: the `--set operator.KEY=V` in force; refused unless the pilot is the operator
/// model (type operator).
std::unique_ptr<Pilot> MakePilot(const std::string& name_or_path, uint64_t seed,
                                 const VehicleParams& vehicle, const Overrides& overrides = {});

/// The human-like operator model's parameters (pilot file `type: operator`).
struct OperatorParams {
  double speed = 2.0;            ///< cruise speed (m/s), capped at full stick forward
  double altitude = 1.6;         ///< cruise altitude (m); NaN: keep the start altitude
  double reaction_time = 0.25;   ///< delay from what it sees to its stick (s)
  double lookahead = 2.2;        ///< how far ahead it notices obstacles (m), mean
  double lookahead_spread = 0.5; ///< per-trial variation of lookahead (m, uniform +-)
  double margin = 0.12;          ///< clearance it aims to keep from surfaces (m), mean
  double margin_spread = 0.1;    ///< per-trial variation of margin (m, uniform +-)
  double dodge_gain = 1.5;       ///< lateral stick (m/s) at full urgency
  double yaw_gain = 1.5;         ///< yaw rate per radian of heading error (1/s)
  double stick_noise = 0.55;     ///< noise on the sticks (m/s, and rad/s scaled by 0.5)
  double noise_time = 0.6;       ///< correlation time of the stick noise (s)
  double caution_after_stop = 1.0;  ///< speed factor for `caution_time` after a stop (1: none)
  double caution_time = 4.0;     ///< s
  double commit_time = 1.5;      ///< s it keeps its escape heading after a hand-back
  double turn_anticipation = 2.5;///< m before a route point where it slows for the turn
};

}  // namespace skystop
