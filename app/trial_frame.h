#pragma once
// One trial's instant as the renderer's input: the one mapping from a Trial to a
// render::FrameInput, for the video capture and the game alike (the game then puts in its
// interpolated pose; each adds its own voxels, track and HUD lines).

#include "engine/render/frame.h"
#include "engine/trial.h"

namespace skystop::app {

inline render::FrameInput TrialFrame(const Trial& trial) {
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
  in.beta = trial.config().safety.beta;
  in.stops_issued = static_cast<int>(trial.Summary().stops.size());
  in.safety_mode = MethodName(trial.method());
  in.voxel_size = trial.map().Resolution();
  return in;
}

}  // namespace skystop::app
