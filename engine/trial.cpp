#include "engine/trial.h"

#include "engine/errors.h"
#include "engine/assets.h"
#include "engine/param_table.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace skystop {

namespace {

/// The sensor as the faults leave it: dropout combined as independent losses, range noise
/// added in quadrature (unchanged, bit for bit, without those faults).
SensorParams SensorWithFaults(SensorParams s, const Faults& f) {
  if (f.sensor_dropout > 0) s.dropout = 1.0 - (1.0 - s.dropout) * (1.0 - f.sensor_dropout);
  if (f.sensor_noise > 0) s.range_noise = std::hypot(s.range_noise, f.sensor_noise);
  return s;
}

}  // namespace

bool ParseMethod(const std::string& s, safety::Method* m) {
  if (s == "off") *m = safety::Method::kOff;
  else if (s == "on") *m = safety::Method::kOn;
  else if (s == "brake") *m = safety::Method::kBrake;
  else if (s == "limiter") *m = safety::Method::kLimiter;
  else return false;
  return true;
}

const char* MethodName(safety::Method m) {
  switch (m) {
    case safety::Method::kOff: return "off";
    case safety::Method::kOn: return "on";
    case safety::Method::kBrake: return "brake";
    case safety::Method::kLimiter: return "limiter";
  }
  return "?";
}

const std::vector<safety::Method>& AllMethods() {
  static const std::vector<safety::Method> k = {safety::Method::kOff, safety::Method::kOn, safety::Method::kBrake,
                                                safety::Method::kLimiter};
  return k;
}

safety::Method NextMethod(safety::Method m, int dir) {
  const std::vector<safety::Method>& all = AllMethods();
  const int n = static_cast<int>(all.size());
  const int i = static_cast<int>(std::find(all.begin(), all.end(), m) - all.begin());
  return all[static_cast<size_t>(((i + dir) % n + n) % n)];
}

TrialConfig MakeTrialConfig(const std::string& world, const std::string& pilot,
                            safety::Method method, uint64_t seed, double max_time,
                            const Overrides& overrides) {
  TrialConfig c;
  c.world = LoadWorld(world, seed);
  c.pilot = pilot;
  c.method = method;
  c.seed = seed;
  c.max_time = max_time;
  c.overrides = overrides;
  c.vehicle = LoadVehicleParams(AssetPath("vehicle.yaml"), overrides);
  c.sensor = LoadSensorParams(AssetPath("sensor.yaml"), overrides);
  c.safety = LoadSafetyParams(AssetPath("safety.yaml"), overrides);
  // The safety module knows the vehicle it protects (the derived parameters; never in a file).
  DeriveSafetyFromVehicle(c.vehicle, &c.safety);
  c.faults = LoadFaults(overrides);
  return c;
}

Trial::Trial(const TrialConfig& config, std::function<long()> clock_us)
    : Trial(config, MakePilot(config.pilot, config.seed, config.vehicle,
                                    OverridesOf(config.overrides, "operator")), std::move(clock_us)) {}

Trial::Trial(const TrialConfig& config, std::unique_ptr<Pilot> pilot, std::function<long()> clock_us)
    : config_(config),
      clock_us_(std::move(clock_us)),
      dt_(config.vehicle.Dt()),
      index_(config_.world, 1.0),
      physics_(config_.world, config_.vehicle),
      sensor_(SensorWithFaults(config_.sensor, config_.faults), config_.seed),
      fault_rng_(config_.seed ^ 0xFA017C0FFEEull) {
  pilot_ = std::move(pilot);
  SKYSTOP_CHECK(pilot_ != nullptr);
  const Faults& f = config_.faults;
  if (f.wind_speed > 0 || f.wind_gust > 0) {
    const double a = fault_rng_.Uniform(0, 2 * M_PI);
    wind_dir_W_ = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  }
  if (f.state_bias > 0) {
    const double a = fault_rng_.Uniform(0, 2 * M_PI);
    bias_W_ = f.state_bias * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  }
  if (f.rotor_efficiency != 1) physics_.SetRotorFactor(0, f.rotor_efficiency);
  if (config_.max_time <= 0) config_.max_time = config_.world.max_time;
  log_every_ = std::max(1, static_cast<int>(std::floor(0.02 / dt_ + 1e-9)));
  physics_.Reset(config_.world.start_W, config_.world.start_yaw, &rotors_);
  body_ = physics_.Body();
  ResetController(body_, config_.world.start_yaw, &ctrl_);
  map_ = std::make_unique<ObservedMap>(config_.sensor.map_resolution, config_.world.bounds_min,
                                       config_.world.bounds_max, config_.sensor.eager_octree,
                                       config_.sensor.carve_range);
  method_ = pending_method_ = config_.method;
  supervisor_ = std::make_unique<safety::Supervisor>(method_, config_.safety);
  supervisor_->SetBounds(config_.world.bounds_min, config_.world.bounds_max);
  summary_.world = config_.world.name;
  summary_.pilot = pilot_->Kind();
  summary_.safety = MethodName(config_.method);
  summary_.seed = config_.seed;
  summary_.overrides = config_.overrides;
  summary_.has_obstacles = !config_.world.obstacles.empty();
  summary_.min_obstacle_distance_m = std::numeric_limits<double>::infinity();
  obstacle_distance_ = index_.NearestDistance(body_.p_W);
  vstate_.p_W = body_.p_W;
  vstate_.v_W = body_.v_W;
  vstate_.a_W.setZero();
  vstate_.j_W.setZero();
  vstate_.yaw = config_.world.start_yaw;
  vstate_.yaw_rate = 0;
  Log();
}

Trial::~Trial() = default;

void Trial::RequestMethod(safety::Method m) { pending_method_ = m; }

void Trial::Step() {
  if (done_) return;
  ApplyPendingMethod();
  Sense();
  ApplyFaults();
  AskPilot();
  const safety::SupervisorOutput out = Supervise();
  Actuate(out);
  const Eigen::Vector3d p_prev = body_.p_W;
  body_ = physics_.Body();
  Estimate();
  Measure(out.track, p_prev);
  Judge();
  if (done_ || step_ % log_every_ == 0) Log();
}

void Trial::ApplyPendingMethod() {
  // A safety mode switched mid-flight (the game's toggle) takes over only while monitoring.
  if (pending_method_ == method_ || supervisor_->state() != safety::SupervisorState::kMonitoring) return;
  method_ = pending_method_;
  supervisor_ = std::make_unique<safety::Supervisor>(method_, config_.safety);
  supervisor_->SetBounds(config_.world.bounds_min, config_.world.bounds_max);
  summary_.safety_changes.emplace_back(t_, MethodName(method_));
}

void Trial::Sense() {
  // At the sensor's rate, from where the vehicle is now; a map latency fault delays the scan.
  const Faults& f = config_.faults;
  if (config_.sensing && t_ + 1e-9 >= next_scan_) {
    sensor_.Take(index_, body_.p_W, &scan_);
    if (f.map_latency > 0) {
      late_scans_.emplace_back(t_ + f.map_latency, scan_);
    } else {
      map_->Insert(scan_);
    }
    next_scan_ += 1.0 / config_.sensor.rate_hz;
  }
  while (!late_scans_.empty() && late_scans_.front().first <= t_ + 1e-9) {
    map_->Insert(late_scans_.front().second);
    late_scans_.pop_front();
  }
}

void Trial::ApplyFaults() {
  const Faults& f = config_.faults;
  if (!rotor_failed_ && t_ + 1e-9 >= f.rotor_fail_at) {
    physics_.SetRotorFactor(0, 0.0);
    rotor_failed_ = true;
  }
  if (f.wind_speed > 0 || f.wind_gust > 0) {
    // Gusts: an Ornstein-Uhlenbeck process per horizontal axis, 2 s correlation time.
    const double tau = 2.0, k = std::sqrt(2 * dt_ / tau) * f.wind_gust;
    for (int i = 0; i < 2; ++i) gust_[i] += -gust_[i] * dt_ / tau + k * fault_rng_.Normal();
    physics_.SetWind(f.wind_speed * wind_dir_W_ + Eigen::Vector3d(gust_.x(), gust_.y(), 0));
  }
}

void Trial::AskPilot() {
  // The pilot sees the screen; its command goes to the supervisor, not the controller.
  PilotView view;
  view.t = t_;
  view.body = body_;
  view.yaw = vstate_.yaw;
  view.world = &config_.world;
  view.index = &index_;
  view.safety_state = supervisor_->state();
  stick_ = pilot_->Command(view);
  if (t_ + 1e-9 >= config_.faults.gamepad_unplug_at) stick_ = StickCommand{};  // the pad is gone: neutral
  pilot_cmd_ = ToWorld(stick_, vstate_.yaw);
}

safety::SupervisorOutput Trial::Supervise() {
  // What the safety module believes: the state estimate, with its faults.
  const Faults& f = config_.faults;
  safety::VehicleState seen = vstate_;
  if (f.state_noise > 0 || f.state_bias > 0) {
    seen.p_W += bias_W_;
    if (f.state_noise > 0)
      for (int i = 0; i < 3; ++i) {
        seen.p_W[i] += f.state_noise * fault_rng_.Normal();
        seen.v_W[i] += f.state_noise * fault_rng_.Normal();
      }
  }
  const long t0 = clock_us_ ? clock_us_() : 0;
  const safety::SupervisorOutput out = supervisor_->Step(t_, seen, pilot_cmd_, *map_);
  if (out.stop_issued) {
    StopEvent ev;
    ev.record = supervisor_->LastStop();
    ev.plan_time_us = clock_us_ ? clock_us_() - t0 : 0;
    last_stop_fallback_ = ev.record.kind == "fallback";
    summary_.stops.push_back(ev);
  }
  AccountStop(out.stop_issued);
  last_tracking_ = out.track;
  return out;
}

void Trial::Actuate(const safety::SupervisorOutput& out) {
  const std::array<double, 4> omega_cmd =
      out.track ? TrackingStep(config_.vehicle, out.reference, body_, &ctrl_)
                : VelocityStep(config_.vehicle, out.velocity, body_, dt_, &ctrl_);
  StepRotors(config_.vehicle, omega_cmd, dt_, &rotors_);
  physics_.Step(rotors_, dt_);
  ++step_;
  t_ = step_ * dt_;
}

void Trial::Estimate() {
  // Exact position, velocity and attitude; acceleration from the velocity change over the
  // step (exact for the integrator), jerk low-passed from its change.
  const Eigen::Vector3d a = (body_.v_W - prev_v_) / dt_;
  const Eigen::Vector3d j_raw = (a - prev_a_) / dt_;
  vstate_.j_W = vstate_.j_W + 0.2 * (j_raw - vstate_.j_W);
  prev_v_ = body_.v_W;
  prev_a_ = a;
  vstate_.p_W = body_.p_W;
  vstate_.v_W = body_.v_W;
  vstate_.a_W = a;
  vstate_.yaw = YawOf(body_.q_WB);
  vstate_.yaw_rate = (body_.q_WB * body_.w_B).z();
}

void Trial::Measure(bool tracked, const Eigen::Vector3d& p_prev) {
  // Metrics from the true world.
  const double speed = body_.v_W.norm();
  const double step_distance = (body_.p_W - p_prev).norm();
  summary_.distance_flown_m += step_distance;
  if (!tracked) {  // the pilot's (possibly limited) command flew this step
    controlled_time_ += dt_;
    controlled_distance_ += step_distance;
  } else {
    summary_.intervention_time_s += dt_;
  }
  summary_.max_speed_mps = std::max(summary_.max_speed_mps, speed);
  obstacle_distance_ = index_.NearestDistance(body_.p_W);
  if (std::isfinite(obstacle_distance_)) {
    dist_sum_ += obstacle_distance_;
    ++dist_n_;
    summary_.min_obstacle_distance_m = std::min(summary_.min_obstacle_distance_m, obstacle_distance_);
  }
}

void Trial::Judge() {
  // Collision, bounds, goal, time: the first that holds ends the trial.
  const Contact c = physics_.FirstContact();
  if (c.touching) {
    summary_.collided = true;
    summary_.collision = {t_, c.p_W, c.object};
    if (method_ == safety::Method::kOn || method_ == safety::Method::kBrake) {
      if (supervisor_->state() == safety::SupervisorState::kStopping)
        summary_.failure_mode = last_stop_fallback_ ? "collision during a fallback stop"
                                                    : "collision while stopping";
      else
        summary_.failure_mode = "collision in free flight";
    } else {
      summary_.failure_mode = "collision";
    }
    Finish("collision");
  } else if (!config_.world.InBounds(body_.p_W)) {
    Finish("out_of_bounds");
  } else if ((body_.p_W - config_.world.goal_W).norm() <= config_.world.goal_radius) {
    Finish("success");
  } else if (t_ >= config_.max_time - 1e-9) {
    summary_.failure_mode = supervisor_->state() == safety::SupervisorState::kMonitoring
                                ? "timeout in flight"
                                : "timeout while held by the safety module";
    Finish("timeout");
  }
}

// Books this control step's phase against the stop in progress (the stop's cost).
void Trial::AccountStop(bool stop_issued) {
  const safety::Phase ph = supervisor_->phase();
  std::vector<StopEvent>& stops = summary_.stops;
  if (stop_issued && stops.size() >= 2) {
    const double h = stops[stops.size() - 2].cost.handback_t;
    stops.back().cost.since_handback_s = t_ - h;  // NaN when it was never handed back
    stops.back().cost.restop = std::isfinite(h) && t_ - h < 2.0 + 1e-9;
  }
  if (!stops.empty()) {
    StopCost& c = stops.back().cost;
    switch (ph) {
      case safety::Phase::kFree: break;
      case safety::Phase::kStopping: c.stop_s += dt_; break;
      case safety::Phase::kAwaitNeutral: c.await_neutral_s += dt_; break;
      case safety::Phase::kNeutralHold: c.recovery_s += dt_; break;
      case safety::Phase::kRefused:
        c.refused_s += dt_;
        if (last_phase_ != safety::Phase::kRefused) ++c.refusals;
        break;
      case safety::Phase::kHandBack: c.handback_t = t_; break;
    }
  }
  last_phase_ = ph;
}

void Trial::RunToEnd() {
  while (!done_) Step();
}

void Trial::Log() {
  TrajectoryRow r;
  r.t = t_;
  r.p = body_.p_W;
  r.v = body_.v_W;
  r.yaw = vstate_.yaw;
  r.state = supervisor_->state();
  r.c_stop_min = supervisor_->diagnostics().c_stop_min;
  r.c_stop_distance = supervisor_->diagnostics().c_stop_distance;
  r.c_stop_angle = supervisor_->diagnostics().c_stop_angle;
  r.c_stop_point_z = supervisor_->diagnostics().c_stop_point_W.z();
  r.obstacle_distance = obstacle_distance_;
  r.cmd = pilot_cmd_;
  rows_.push_back(r);
}

void Trial::Finish(const std::string& outcome) {
  done_ = true;
  summary_.outcome = outcome;
  summary_.time_s = t_;
  summary_.mean_speed_mps = t_ > 0 ? summary_.distance_flown_m / t_ : 0;
  summary_.controlled_mean_speed_mps = controlled_time_ > 0 ? controlled_distance_ / controlled_time_ : 0;
  summary_.mean_obstacle_distance_m = dist_n_ ? dist_sum_ / dist_n_ : 0;
  if (!std::isfinite(summary_.min_obstacle_distance_m)) summary_.min_obstacle_distance_m = 0;
}

namespace {
double R(double x, double scale = 1e4) { return std::round(x * scale) / scale; }
}  // namespace

std::string SummaryJson(const TrialSummary& s, int indent) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["world"] = s.world;
  j["pilot"] = s.pilot;
  j["safety"] = s.safety;
  j["seed"] = s.seed;
  j["outcome"] = s.outcome;
  j["collided"] = s.collided;
  if (s.collided) {
    j["collision"] = {{"t", R(s.collision.t)},
                      {"position", {R(s.collision.p_W.x()), R(s.collision.p_W.y()), R(s.collision.p_W.z())}},
                      {"object", s.collision.object}};
  } else {
    j["collision"] = nullptr;
  }
  j["time_s"] = R(s.time_s);
  j["distance_flown_m"] = R(s.distance_flown_m);
  j["mean_speed_mps"] = R(s.mean_speed_mps);
  j["max_speed_mps"] = R(s.max_speed_mps);
  // With no obstacles in the world there is no distance to report: 0 and has_obstacles false.
  j["mean_obstacle_distance_m"] = R(s.mean_obstacle_distance_m);
  j["min_obstacle_distance_m"] = R(s.min_obstacle_distance_m);
  j["has_obstacles"] = s.has_obstacles;
  if (!s.safety_changes.empty()) {
    ordered_json ch = ordered_json::array();
    for (const auto& c : s.safety_changes) ch.push_back({{"t", R(c.first)}, {"safety", c.second}});
    j["safety_changes"] = ch;
  }
  ordered_json ov = ordered_json::object(), faults = ordered_json::object();
  for (const Override& o : s.overrides)
    (o.section == "fault" ? faults[o.key] : ov[o.Name()]) = ordered_json::parse(o.value);
  j["overrides"] = ov;
  j["faults"] = faults;
  j["stops_issued"] = s.stops.size();
  ordered_json stops = ordered_json::array();
  for (const StopEvent& e : s.stops) {
    const safety::StopRecord& r = e.record;
    stops.push_back({{"t", R(r.t)},
                     {"speed_mps", R(r.speed_mps)},
                     {"obstacle_distance_m", R(r.obstacle_distance_m)},
                     {"angle_deg", R(r.angle_deg, 100)},
                     {"c_stop", R(r.c_stop)},
                     {"kind", r.kind},
                     {"trigger", r.trigger},
                     {"candidates_tried", r.candidates_tried},
                     {"plan_time_us", e.plan_time_us},
                     {"position", {R(r.p_W.x()), R(r.p_W.y()), R(r.p_W.z())}},
                     {"obstacle_point", {R(r.trigger_W.x()), R(r.trigger_W.y()), R(r.trigger_W.z())}},
                     {"cost", {{"stop_s", R(e.cost.stop_s)},
                               {"await_neutral_s", R(e.cost.await_neutral_s)},
                               {"recovery_s", R(e.cost.recovery_s)},
                               {"refused_s", R(e.cost.refused_s)},
                               {"refusals", e.cost.refusals},
                               {"handed_back", std::isfinite(e.cost.handback_t)},
                               {"restop", e.cost.restop}}}});
  }
  j["stops"] = stops;
  j["failure_mode"] = s.failure_mode;
  j["intervention_time_s"] = R(s.intervention_time_s);
  j["controlled_mean_speed_mps"] = R(s.controlled_mean_speed_mps);
  return j.dump(indent);
}

std::string TrajectoryCsvHeader() {
  return "t,x,y,z,vx,vy,vz,yaw,safety_state,c_stop_min,speed,obstacle_distance,cmd_vx,cmd_vy,"
         "cmd_vz,cmd_yaw_rate,c_stop_point_distance,c_stop_point_angle_deg,c_stop_point_z";
}

void WriteTrajectoryCsv(const std::vector<TrajectoryRow>& rows, std::ostream& out) {
  out << TrajectoryCsvHeader() << "\n";
  char buf[512];
  for (const TrajectoryRow& r : rows) {
    std::snprintf(buf, sizeof buf,
                  "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%s,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,"
                  "%.4f,%.2f,%.3f\n",
                  r.t, r.p.x(), r.p.y(), r.p.z(), r.v.x(), r.v.y(), r.v.z(), r.yaw,
                  safety::ToString(r.state), r.c_stop_min, r.v.norm(), r.obstacle_distance,
                  r.cmd.v_W.x(), r.cmd.v_W.y(), r.cmd.v_W.z(), r.cmd.yaw_rate, r.c_stop_distance,
                  r.c_stop_angle * 180.0 / M_PI, r.c_stop_point_z);
    out << buf;
  }
}

}  // namespace skystop
