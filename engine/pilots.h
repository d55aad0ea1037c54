#pragma once
// Pilots produce the operator's stick commands (interfaces.md section 3): a velocity in the
// vehicle's heading frame (forward, left, up) and a yaw rate. Built-in kinds: timeline
// (raw stick inputs), waypoints (blind to obstacles), operator (a human-like model), and
// trained (the operator model, holds handled as the trainee guidance teaches).

#include "engine/controller.h"
#include "engine/override.h"
#include "engine/world.h"
#include "safety/supervisor.h"

#include <cstdint>
#include <functional>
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

/// What a pilot may look at: the true vehicle state and arena (a human sees the screen),
/// whether the safety module has taken over, and the guidance the game shows while held.
struct PilotView {
  double t = 0.0;
  BodyState body;
  double yaw = 0.0;
  const World* world = nullptr;
  const WorldIndex* index = nullptr;
  safety::SupervisorState safety_state = safety::SupervisorState::kMonitoring;
  /// The supervisor's phase of the latest step: what the guidance banner says ("release the
  /// sticks" while kAwaitNeutral, "push toward a green arrow" once kNeutralHold).
  safety::Phase safety_phase = safety::Phase::kFree;
  /// While held: the guidance's arrows, the hand-back rule's verdict per direction sector
  /// (engine/guidance.h HandBackSectors: 1 accepted, 0 refused; empty when not held). Judged
  /// only when called, and calling changes nothing; empty function: no guidance.
  std::function<std::vector<int8_t>()> handback_sectors;
};

/// A source of stick commands, stepped at the control rate.
class Pilot {
 public:
  virtual ~Pilot() = default;
  /// "timeline", "waypoints", "operator", "trained", or the file's type.
  virtual std::string Kind() const = 0;
  virtual StickCommand Command(const PilotView& view) = 0;
  /// A copy that goes on from here exactly as this one would (a trial's saved state holds
  /// one). Live input is not state: a live pilot's copies share their stick source.
  virtual std::unique_ptr<Pilot> Clone() const = 0;
};

/// A pilot held by value: copying it clones the pilot (TrialState holds one).
class PilotHolder {
 public:
  PilotHolder() = default;
  explicit PilotHolder(std::unique_ptr<Pilot> p) : p_(std::move(p)) {}
  PilotHolder(const PilotHolder& o) : p_(o.p_ ? o.p_->Clone() : nullptr) {}
  PilotHolder& operator=(const PilotHolder& o) {
    if (this != &o) p_ = o.p_ ? o.p_->Clone() : nullptr;
    return *this;
  }
  PilotHolder(PilotHolder&&) = default;
  PilotHolder& operator=(PilotHolder&&) = default;
  Pilot* get() const { return p_.get(); }
  Pilot* operator->() const { return p_.get(); }
  explicit operator bool() const { return p_ != nullptr; }

 private:
  std::unique_ptr<Pilot> p_;
};

/// Resolves a built-in name ("operator", "timeline"... see pilots.cpp) or loads a pilot file.
/// `seed` drives the operator model's per-trial variation and noise. Throws InputError.
/// `overrides`: the `--set operator.KEY=V` in force; refused unless the pilot is the operator
/// model (type operator or trained).
std::unique_ptr<Pilot> MakePilot(const std::string& name_or_path, uint64_t seed,
                                 const VehicleParams& vehicle, const Overrides& overrides = {});

/// The human-like operator model's parameters (pilot file `type: operator`, and `type: trained`:
/// the same model and parameters, holds flown as the guidance teaches).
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
  double stick_noise = 0.55;     ///< noise on the sticks (m/s; forward and yaw scaled, see below)
  double noise_time = 0.6;       ///< correlation time of the stick noise (s)
  double caution_after_stop = 1.0;  ///< speed factor for `caution_time` after a stop (1: none)
  double caution_time = 4.0;     ///< s
  double commit_time = 1.5;      ///< s it keeps its escape heading after a hand-back
  double turn_anticipation = 2.5;///< m before a route point where it slows for the turn
  // Behaviour constants (the calibration above left them as they are; each has a unit test).
  double think_period = 0.04;    ///< s between decisions (25 Hz)
  double climb_gain = 1.2;       ///< vertical stick (m/s) per metre below the target height
  double route_reach = 1.0;      ///< m (horizontal) at which a route point counts as passed
  double lookahead_min = 0.5;    ///< m, floor of the per-seed lookahead
  double speed_factor_min = 0.92;  ///< per-seed cruise speed factor, drawn in [min, max]
  double speed_factor_max = 1.05;
  double moving_speed = 0.3;       ///< m/s above which it dodges along its motion, else its heading
  // Dodging: probe along the motion, then left and right of the first blocked point.
  double dodge_probe_start = 0.3;  ///< m, first probe point
  double dodge_probe_step = 0.2;   ///< m between probe points
  double dodge_probe_near = 0.7;   ///< m beside the blocked point, first side probe
  double dodge_probe_far = 1.4;    ///< m, second side probe
  double dodge_heading_bias = 0.4; ///< rad of heading towards the free side at full urgency
  double dodge_side_probe = 0.5;   ///< m to the dodge side where it checks its own room
  double dodge_room_scale = 0.5;   ///< m of room beyond its margin for a full lateral stick
  // Recovery after a stop: yaw in place to a free heading, then push along it.
  double recovery_yaw_boost = 2.0;       ///< yaw gain factor while held
  double recovery_align = 0.12;          ///< rad of heading error that counts as aligned
  double recovery_speed_fraction = 0.5;  ///< of speed, pushed along the escape heading
  double recovery_give_up = 1.5;         ///< s aligned but still held before it looks elsewhere
  double recovery_search_step = 15.0;    ///< deg between the headings it considers
  int recovery_search_steps = 12;        ///< headings each side of the target direction
  double recovery_extra_clearance = 0.15;  ///< m beyond its margin a heading must look clear by
  double recovery_turnaround_step = 0.5;   ///< rad: nothing looks clear: turn around, this much off per retry
  // Speed: slowing for heading error and route turns, and homing in on the goal.
  double turn_speed_floor = 0.35;   ///< lowest speed factor for a large heading error
  double route_turn_min_speed = 0.5;  ///< m/s at the sharpest route turn
  double route_turn_slowdown = 0.6;   ///< speed cut at a right-angle route turn (fraction)
  double goal_approach_speed = 0.3;   ///< m/s at the goal (speed <= this + gain x distance)
  double goal_approach_gain = 0.8;    ///< 1/s
  double goal_focus_distance = 3.0;   ///< m from the goal where it starts to steady the sticks
  double goal_drift_gain = 1.2;       ///< 1/s: lateral stick against sideways drift at the goal
  double noise_forward_scale = 0.5;   ///< forward stick noise, as a fraction of stick_noise
  double noise_yaw_scale = 0.5;       ///< yaw stick noise (rad/s per m/s of stick_noise)
};

}  // namespace skystop
