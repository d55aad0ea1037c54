#include "safety/supervisor.h"

#include "safety/escape.h"
#include "safety/limiter.h"
#include "safety/monitor.h"
#include "safety/stop_planner.h"

#include <cmath>

namespace skystop::safety {

const char* ToString(SupervisorState s) {
  switch (s) {
    case SupervisorState::kMonitoring: return "monitoring";
    case SupervisorState::kStopping: return "stopping";
    case SupervisorState::kHolding: return "holding";
  }
  return "monitoring";
}

const char* ToString(Phase p) {
  switch (p) {
    case Phase::kFree: return "free";
    case Phase::kStopping: return "stopping";
    case Phase::kAwaitNeutral: return "await_neutral";
    case Phase::kNeutralHold: return "neutral_hold";
    case Phase::kRefused: return "refused";
    case Phase::kHandBack: return "hand_back";
  }
  return "free";
}

const char* ToString(Refusal r) {
  switch (r) {
    case Refusal::kNone: return "none";
    case Refusal::kNotNeutral: return "not_neutral";
    case Refusal::kCStop: return "c_stop";
    case Refusal::kAlwaysStop: return "always_stop";
    case Refusal::kPath: return "path";
    case Refusal::kAhead: return "ahead";
  }
  return "none";
}

struct Supervisor::Impl {
  Impl(Method m, const SafetyParams& p)
      : method(m), params(p), monitor(p), handback_monitor(p), planner(p), limiter(p) {}

  Method method;
  SafetyParams params;
  Monitor monitor;
  mutable Monitor handback_monitor;  ///< scratch buffers only: judging changes no state
  StopPlanner planner;
  VelocityLimiter limiter;

  SupervisorState state = SupervisorState::kMonitoring;
  Phase phase = Phase::kFree;
  StopRecord last_stop;
  Diagnostics diag;
  StopTrajectory traj;
  int stops = 0;
  double last_t = kNaN;
  // Holding:
  Eigen::Vector3d hold_p_W = Eigen::Vector3d::Zero();
  double hold_yaw = 0.0;
  bool neutral_seen = false;
  double hold_start_t = kNaN, handback_t = kNaN;
  HandBackVerdict last_handback;

  // The hand-back rule (supervisor.h) for the command v_cmd (after the speed envelope) from
  // the hold point, the sticks centred since the stop.
  HandBackVerdict JudgeHandBack(const Eigen::Vector3d& v_cmd, const MapQuery& map) const {
    // The commanded motion, swept from the hold point for its stopping distance plus
    // handback_horizon seconds of it, must not trigger the monitor (C_stop, always-stop,
    // swept path): control is returned only into motion that is safe for a while.
    // And the monitor must stay quiet along that motion for handback_horizon seconds: it is
    // evaluated from the points the command reaches every kHandbackStep seconds, so a
    // command at an obstacle a little further ahead is refused now rather than handed back
    // and stopped again a moment later (a re-stop caused by the hand-back itself).
    // The direction is judged at the speed the pilot will fly on at: its command, or, when
    // handback_resume_speed, the speed the stop interrupted if that is more (a pilot eases
    // the stick out and then flies on as before; judged at the eased speed, a direction at
    // an obstacle 1.8 m ahead passes at 1 m/s and is stopped again 0.5 s later at 1.5 m/s).
    Eigen::Vector3d v_eval = v_cmd;
    const double cmd = v_eval.norm();
    if (params.handback_resume_speed && cmd > 0.0) {
      const double resume = std::min(last_stop.speed_mps, EnvelopeSpeed(params));
      if (resume > cmd) v_eval *= resume / cmd;
    }
    HandBackVerdict v;
    auto refused = [&](const MonitorResult& r, Refusal why) {
      v.reason = why;
      v.c_stop = r.trigger_c_stop;
      v.distance = (r.trigger_W - hold_p_W).norm();
      v.point_W = r.trigger_W;
      return v;
    };
    const double look = params.handback_horizon * v_eval.norm();
    const MonitorResult first = handback_monitor.Evaluate(hold_p_W, v_eval, map, nullptr, look);
    if (first.stop) {
      const Refusal why = first.trigger_c_stop < params.beta ? Refusal::kCStop
                          : first.always_stop                ? Refusal::kAlwaysStop
                                                             : Refusal::kPath;
      return refused(first, why);
    }
    constexpr double kHandbackStep = 0.1;  // s
    for (double tau = kHandbackStep; tau <= params.handback_horizon + 1e-9; tau += kHandbackStep) {
      const Eigen::Vector3d ahead = hold_p_W + tau * v_eval;
      const MonitorResult r = handback_monitor.Evaluate(ahead, v_eval, map);
      if (r.stop) return refused(r, Refusal::kAhead);
    }
    v.accept = true;
    return v;
  }

  // Issues a stop at time t from `state`, triggered by `m`.
  void IssueStop(double t, const VehicleState& s, const MonitorResult& m, const MapQuery& map) {
    diag.grid_W.clear();
    diag.grid_cost.clear();
    diag.sampled_W.clear();
    diag.sampled_verdict.clear();
    diag.stop_path_W.clear();
    StopRecord rec;
    rec.t = t;
    rec.speed_mps = s.v_W.norm();
    rec.obstacle_distance_m = m.trigger_distance;
    rec.angle_deg = m.trigger_angle * 180.0 / 3.14159265358979323846;
    rec.c_stop = m.trigger_c_stop;
    rec.trigger = m.trigger_c_stop < params.beta ? "c_stop" : m.always_stop ? "always_stop" : "path";
    rec.p_W = s.p_W;
    rec.trigger_W = m.trigger_W;
    if (method == Method::kBrake) {
      traj = planner.Brake(t, s);
      rec.kind = "fallback";
      rec.candidates_tried = 0;
    } else {
      // Seed: the configured seed mixed with the stop's index (deterministic per trial).
      const uint64_t seed = params.seed ^ (0x9E3779B97F4A7C15ull * (stops + 1));
      const bool escape = planner.Plan(t, s, map, seed, &traj);
      rec.kind = escape ? "escape" : "fallback";
      rec.candidates_tried = planner.candidates_tried();
      diag.grid_W = planner.grid();
      diag.grid_cost = planner.grid_cost();
      for (size_t c = 0; c < planner.samples().size(); ++c) {
        diag.sampled_W.push_back(planner.grid()[planner.samples()[c]]);
        diag.sampled_verdict.push_back(planner.verdicts()[c]);
      }
    }
    const double end = traj.EndTime();
    for (double tt = t; tt < end; tt += 0.02) diag.stop_path_W.push_back(traj.At(tt).p_W);
    diag.stop_path_W.push_back(traj.EndPosition());
    ++stops;
    last_stop = rec;
    state = SupervisorState::kStopping;
  }

  SupervisorOutput Hold(double dt, const VelocityCommand& pilot) {
    hold_yaw += pilot.yaw_rate * dt;  // in-place yaw passes through
    SupervisorOutput out;
    out.track = true;
    out.reference.p_W = hold_p_W;
    out.reference.yaw = hold_yaw;
    out.reference.yaw_rate = pilot.yaw_rate;
    return out;
  }
};

Supervisor::Supervisor(Method method, const SafetyParams& params)
    : impl_(std::make_unique<Impl>(method, params)) {}
Supervisor::~Supervisor() = default;
Supervisor::Supervisor(const Supervisor& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Supervisor::Supervisor(Supervisor&& other) noexcept = default;
Supervisor& Supervisor::operator=(Supervisor&& other) noexcept = default;
Supervisor& Supervisor::operator=(const Supervisor& other) {
  if (this == &other) return *this;
  if (impl_) *impl_ = *other.impl_;
  else impl_ = std::make_unique<Impl>(*other.impl_);  // (this one was moved from)
  return *this;
}

void Supervisor::SetBounds(const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W) {
  Bounds b;
  b.lo_W = lo_W;
  b.hi_W = hi_W;
  impl_->planner.SetBounds(b);
}

void Supervisor::SetPlanProfile(PlanProfile* profile) { impl_->planner.SetProfile(profile); }
SupervisorState Supervisor::state() const { return impl_->state; }
Phase Supervisor::phase() const { return impl_->phase; }
const StopRecord& Supervisor::LastStop() const { return impl_->last_stop; }
const Diagnostics& Supervisor::diagnostics() const { return impl_->diag; }
Method Supervisor::method() const { return impl_->method; }
int Supervisor::stops_issued() const { return impl_->stops; }
const HandBackVerdict& Supervisor::LastHandBack() const { return impl_->last_handback; }
double Supervisor::hold_start_t() const { return impl_->hold_start_t; }
double Supervisor::handback_t() const { return impl_->handback_t; }

HandBackVerdict Supervisor::JudgeHandBack(const Eigen::Vector3d& v_cmd_W, const MapQuery& map) const {
  const Impl& m = *impl_;
  if (m.state != SupervisorState::kHolding) {
    HandBackVerdict v;
    v.accept = true;
    return v;
  }
  Eigen::Vector3d v = v_cmd_W;
  const double cap = EnvelopeSpeed(m.params), n = v.norm();
  if (n > cap) v *= cap / n;  // the speed envelope, as Step() applies it first
  return m.JudgeHandBack(v, map);
}

SupervisorOutput Supervisor::Step(double t, const VehicleState& state,
                                  const VelocityCommand& pilot, const MapQuery& map) {
  Impl& m = *impl_;
  const double dt = std::isfinite(m.last_t) ? std::max(0.0, t - m.last_t) : 0.0;
  m.last_t = t;

  // The monitor runs every step (for c_stop_min logging under every method).
  MonitorResult verdict;
  if (state.IsValid()) {
    verdict = m.monitor.Evaluate(state.p_W, state.v_W, map, &m.diag.queried_W);
  } else {
    m.diag.queried_W.clear();
  }
  m.diag.c_stop_min = verdict.c_stop_min;
  m.diag.c_stop_distance = verdict.min_distance;
  m.diag.c_stop_angle = verdict.min_angle;
  m.diag.c_stop_point_W = verdict.min_point_W;

  SupervisorOutput out;
  out.velocity = pilot;
  m.phase = Phase::kFree;
  switch (m.method) {
    case Method::kOff:
      return out;
    case Method::kLimiter:
      if (state.IsValid()) out.velocity = m.limiter.Limit(state.p_W, state.v_W, pilot, map);
      return out;
    case Method::kOn:
    case Method::kBrake:
      break;
  }
  {
    // The speed envelope: never faster than can be stopped within the certified range.
    const double cap = EnvelopeSpeed(m.params);
    const double cmd = out.velocity.v_W.norm();
    if (cmd > cap) out.velocity.v_W *= cap / cmd;
  }

  if (m.state == SupervisorState::kMonitoring) {
    if (!verdict.stop) return out;  // the pilot flies
    m.IssueStop(t, state, verdict, map);
    out.stop_issued = true;
  }
  if (m.state == SupervisorState::kStopping) {
    if (t < m.traj.EndTime()) {
      m.phase = Phase::kStopping;
      out.track = true;
      out.reference = m.traj.At(t);
      return out;
    }
    m.state = SupervisorState::kHolding;
    m.hold_p_W = m.traj.EndPosition();
    m.hold_yaw = m.traj.EndYaw();
    m.neutral_seen = false;
    m.hold_start_t = t;
  }
  // Holding. Hand-back rule (see supervisor.h).
  const bool neutral = pilot.v_W.norm() < m.params.neutral_threshold;
  m.phase = Phase::kAwaitNeutral;
  m.last_handback = HandBackVerdict{};
  m.last_handback.reason = m.neutral_seen ? Refusal::kNone : Refusal::kNotNeutral;
  if (neutral) {
    m.neutral_seen = true;
    m.phase = Phase::kNeutralHold;
    m.last_handback.reason = Refusal::kNone;
  } else if (m.neutral_seen) {
    m.phase = Phase::kRefused;
    m.last_handback = m.JudgeHandBack(out.velocity.v_W, map);
    if (m.last_handback.accept) {
      m.state = SupervisorState::kMonitoring;
      m.phase = Phase::kHandBack;
      m.handback_t = t;
      return out;  // track = false: the pilot's command, the controller ramps to it
    }
  }
  SupervisorOutput hold = m.Hold(dt, pilot);
  hold.stop_issued = out.stop_issued;
  return hold;
}

}  // namespace skystop::safety
