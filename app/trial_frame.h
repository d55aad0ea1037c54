#pragma once
// One trial's instant as the renderer's input: the one mapping from a Trial to a
// render::FrameInput, for the video capture and the game alike (the game then puts in its
// interpolated pose; each adds its own voxels, track and HUD lines).

#include "engine/guidance.h"
#include "engine/render/frame.h"
#include "engine/trial.h"

#include <cmath>
#include <string>
#include <vector>

namespace skystop::app {

/// Directions the guidance judges while held (every 22.5 degrees; engine/guidance.h).
using ::skystop::kGuidanceSectors;

/// The accepted pushes of the last hold asked about, kept while nothing they depend on has
/// changed: the hold (the stop's index and start), and the map (it only grows, so equal cell
/// counts mean the same map). A frame loop passes one so that the 16 judgements are made
/// when a scan brings something new (at most at the scan rate), not every frame. With
/// per_call below kGuidanceSectors a new map's judgements are spread over frames, per_call
/// directions a call, round the circle (the others keep the previous map's verdicts until
/// their turn): the game's frames stay even (16 at once are 2.5 ms of a 13 ms frame); a new
/// hold is always judged whole at once.
struct GuidanceCache {
  int stops = -1;
  double hold_start_t = 0;
  size_t occupied = 0, free = 0;
  std::vector<int8_t> accepted;
  int per_call = kGuidanceSectors;
  int pending = 0;  ///< directions still to judge against the current map
  int next = 0;     ///< the next direction to judge
};

/// The safety net's guidance at this instant: what it does, and (while held) which
/// full-stick pushes the hand-back rule would accept. Asking changes nothing in the trial.
inline render::Guidance TrialGuidance(const Trial& trial, GuidanceCache* cache = nullptr) {
  const safety::Supervisor& sup = trial.supervisor();
  render::Guidance g;
  g.phase = sup.phase();
  g.last = sup.LastHandBack();
  g.yaw = trial.vehicle_state().yaw;
  g.beta = trial.config().safety.beta;
  if (std::isfinite(sup.handback_t())) g.since_handback_s = trial.t() - sup.handback_t();
  if (sup.state() != safety::SupervisorState::kHolding) return g;
  g.held_s = trial.t() - sup.hold_start_t();
  const size_t occupied = trial.map().OccupiedCentres().size(), free = trial.map().FreeCells();
  const double speed = trial.config().vehicle.teleop.forward_speed;
  // The same verdicts the `trained` pilot sees (engine/guidance.h, PilotView::handback_sectors).
  auto judge = [&](int k) { return HandBackSector(sup, trial.map(), speed, k); };
  if (cache && cache->stops == sup.stops_issued() && cache->hold_start_t == sup.hold_start_t() &&
      cache->accepted.size() == static_cast<size_t>(kGuidanceSectors)) {
    if (cache->occupied != occupied || cache->free != free) {  // a new map: judge it again
      cache->occupied = occupied;
      cache->free = free;
      cache->pending = kGuidanceSectors;
    }
    for (int i = 0; i < cache->per_call && cache->pending > 0; ++i, --cache->pending) {
      cache->accepted[static_cast<size_t>(cache->next)] = judge(cache->next);
      cache->next = (cache->next + 1) % kGuidanceSectors;
    }
    g.accepted = cache->accepted;
    return g;
  }
  g.accepted = HandBackSectors(sup, trial.map(), speed);
  if (cache) {
    cache->stops = sup.stops_issued();
    cache->hold_start_t = sup.hold_start_t();
    cache->occupied = occupied;
    cache->free = free;
    cache->accepted = g.accepted;
    cache->pending = 0;
  }
  return g;
}

/// Who flew, for a HUD: "operator NAME" for a session a person flew (the trial's pilot is
/// the game's "player"), else "pilot KIND" ("pilot operator", the calibrated model).
inline std::string FlownBy(const std::string& pilot, const std::string& operator_name) {
  if (pilot == "player" && !operator_name.empty()) return "operator " + operator_name;
  return "pilot " + pilot;
}

inline render::FrameInput TrialFrame(const Trial& trial, GuidanceCache* cache = nullptr) {
  render::FrameInput in;
  in.world = &trial.world();
  in.p_W = trial.body().p_W;
  in.q_WB = trial.body().q_WB;
  in.rotor_angle = trial.rotors().angle;
  in.arm_length = trial.config().vehicle.arm_length;
  in.rotor_radius = trial.config().vehicle.rotor_radius;
  in.speed = trial.body().v_W.norm();
  in.t = trial.t();
  const safety::Supervisor& sup = trial.supervisor();
  in.has_safety = trial.method() != safety::Method::kOff;
  in.diag = &sup.diagnostics();
  in.state = sup.state();
  in.c_stop_min = sup.diagnostics().c_stop_min;
  if (sup.state() != safety::SupervisorState::kMonitoring && sup.stops_issued() > 0)
    in.c_stop_at_stop = sup.LastStop().c_stop;
  in.beta = trial.config().safety.beta;
  in.stops_issued = static_cast<int>(trial.Summary().stops.size());
  in.safety_mode = MethodName(trial.method());
  in.voxel_size = trial.map().Resolution();
  if (in.has_safety) in.guidance = TrialGuidance(trial, cache);
  if (sup.stops_issued() > 0) in.plan_age_s = trial.t() - sup.LastStop().t;
  const TrialSummary& s = trial.Summary();
  if (s.collided) {
    in.collided = true;
    in.collision_W = s.collision.p_W;
    in.collision_object = s.collision.object;
  }
  return in;
}

}  // namespace skystop::app
