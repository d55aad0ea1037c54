#include "engine/trial.h"

#include "engine/errors.h"
#include "engine/guidance.h"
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
      s_(ObservedMap(config_.sensor.map_resolution, config_.world.bounds_min, config_.world.bounds_max,
                     config_.sensor.eager_octree, config_.sensor.carve_range),
         MakeSupervisor(config_.method)) {
  SKYSTOP_CHECK(pilot != nullptr);
  s_.pilot = PilotHolder(std::move(pilot));
  s_.sensor_noise = RangeSensor::NoiseStream(config_.seed);
  s_.fault_rng = Rng(config_.seed ^ 0xFA017C0FFEEull);
  const Faults& f = config_.faults;
  if (f.wind_speed > 0 || f.wind_gust > 0) {
    const double a = s_.fault_rng.Uniform(0, 2 * M_PI);
    s_.wind_dir_W = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  }
  if (f.state_bias > 0) {
    const double a = s_.fault_rng.Uniform(0, 2 * M_PI);
    s_.bias_W = f.state_bias * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
  }
  if (f.rotor_efficiency != 1) physics_.SetRotorFactor(0, f.rotor_efficiency);
  if (config_.max_time <= 0) config_.max_time = config_.world.max_time;
  log_every_ = std::max(1, static_cast<int>(std::floor(0.02 / dt_ + 1e-9)));
  physics_.Reset(config_.world.start_W, config_.world.start_yaw, &s_.rotors);
  s_.body = physics_.Body();
  ResetController(s_.body, config_.world.start_yaw, &s_.ctrl);
  s_.method = s_.pending_method = config_.method;
  s_.metrics.summary.world = config_.world.name;
  s_.metrics.summary.pilot = s_.pilot->Kind();
  s_.metrics.summary.safety = MethodName(config_.method);
  s_.metrics.summary.seed = config_.seed;
  s_.metrics.summary.overrides = config_.overrides;
  s_.metrics.summary.has_obstacles = !config_.world.obstacles.empty();
  s_.metrics.summary.min_obstacle_distance_m = std::numeric_limits<double>::infinity();
  s_.metrics.obstacle_distance = index_.NearestDistance(s_.body.p_W);
  s_.vstate.p_W = s_.body.p_W;
  s_.vstate.v_W = s_.body.v_W;
  s_.vstate.a_W.setZero();
  s_.vstate.j_W.setZero();
  s_.vstate.yaw = config_.world.start_yaw;
  s_.vstate.yaw_rate = 0;
  Log();
}

Trial::~Trial() = default;

safety::Supervisor Trial::MakeSupervisor(safety::Method m) const {
  safety::Supervisor sup(m, config_.safety);
  sup.SetBounds(config_.world.bounds_min, config_.world.bounds_max);
  return sup;
}

TrialState Trial::Save() const {
  TrialState s = s_;
  s.physics = physics_.Save();
  return s;
}

void Trial::SaveTo(TrialState* out) const {
  *out = s_;
  out->physics = physics_.Save();
}

void Trial::Restore(const TrialState& state) {
  s_ = state;
  physics_.Restore(s_.physics);
}

void Trial::SetMaxTime(double max_time) {
  SKYSTOP_CHECK(max_time > 0);
  config_.max_time = max_time;
}

void Trial::SetPilot(std::unique_ptr<Pilot> pilot) {
  SKYSTOP_CHECK(pilot != nullptr);
  s_.pilot = PilotHolder(std::move(pilot));
}

void Trial::RequestMethod(safety::Method m) { s_.pending_method = m; }

void Trial::Step() {
  if (s_.done) return;
  ApplyPendingMethod();
  Sense();
  ApplyFaults();
  AskPilot();
  const safety::SupervisorOutput out = Supervise();
  Actuate(out);
  const Eigen::Vector3d p_prev = s_.body.p_W;
  s_.body = physics_.Body();
  Estimate();
  Measure(out.track, p_prev);
  Judge();
  if (s_.done || s_.step % log_every_ == 0) Log();
}

void Trial::ApplyPendingMethod() {
  // A safety mode switched mid-flight (the game's toggle) takes over only while monitoring.
  if (s_.pending_method == s_.method || s_.supervisor.state() != safety::SupervisorState::kMonitoring) return;
  s_.method = s_.pending_method;
  s_.supervisor = MakeSupervisor(s_.method);
  s_.metrics.summary.safety_changes.emplace_back(s_.t, MethodName(s_.method));
}

void Trial::Sense() {
  // At the sensor's rate, from where the vehicle is now; a map latency fault delays the scan.
  const Faults& f = config_.faults;
  if (config_.sensing && s_.t + 1e-9 >= s_.next_scan) {
    sensor_.Take(index_, s_.body.p_W, &s_.sensor_noise, &scan_);
    if (f.map_latency > 0) {
      s_.late_scans.emplace_back(s_.t + f.map_latency, scan_);
    } else {
      s_.map.Insert(scan_);
    }
    s_.next_scan += 1.0 / config_.sensor.rate_hz;
  }
  while (!s_.late_scans.empty() && s_.late_scans.front().first <= s_.t + 1e-9) {
    s_.map.Insert(s_.late_scans.front().second);
    s_.late_scans.pop_front();
  }
}

void Trial::ApplyFaults() {
  const Faults& f = config_.faults;
  if (!s_.rotor_failed && s_.t + 1e-9 >= f.rotor_fail_at) {
    physics_.SetRotorFactor(0, 0.0);
    s_.rotor_failed = true;
  }
  if (f.wind_speed > 0 || f.wind_gust > 0) {
    // Gusts: an Ornstein-Uhlenbeck process per horizontal axis, 2 s correlation time.
    const double tau = 2.0, k = std::sqrt(2 * dt_ / tau) * f.wind_gust;
    for (int i = 0; i < 2; ++i) s_.gust[i] += -s_.gust[i] * dt_ / tau + k * s_.fault_rng.Normal();
    physics_.SetWind(f.wind_speed * s_.wind_dir_W + Eigen::Vector3d(s_.gust.x(), s_.gust.y(), 0));
  }
}

void Trial::AskPilot() {
  // The pilot sees the screen; its command goes to the supervisor, not the controller.
  PilotView view;
  view.t = s_.t;
  view.body = s_.body;
  view.yaw = s_.vstate.yaw;
  view.world = &config_.world;
  view.index = &index_;
  view.safety_state = s_.supervisor.state();
  view.safety_phase = s_.supervisor.phase();
  view.handback_sectors = [this] {
    return HandBackSectors(s_.supervisor, s_.map, config_.vehicle.teleop.forward_speed);
  };
  s_.stick = s_.pilot->Command(view);
  if (s_.t + 1e-9 >= config_.faults.gamepad_unplug_at) s_.stick = StickCommand{};  // the pad is gone: neutral
  s_.pilot_cmd = ToWorld(s_.stick, s_.vstate.yaw);
}

safety::SupervisorOutput Trial::Supervise() {
  // What the safety module believes: the state estimate, with its faults.
  const Faults& f = config_.faults;
  safety::VehicleState seen = s_.vstate;
  if (f.state_noise > 0 || f.state_bias > 0) {
    seen.p_W += s_.bias_W;
    if (f.state_noise > 0)
      for (int i = 0; i < 3; ++i) {
        seen.p_W[i] += f.state_noise * s_.fault_rng.Normal();
        seen.v_W[i] += f.state_noise * s_.fault_rng.Normal();
      }
  }
  const long t0 = clock_us_ ? clock_us_() : 0;
  const safety::SupervisorOutput out = s_.supervisor.Step(s_.t, seen, s_.pilot_cmd, s_.map);
  s_.seen = seen;
  s_.last_out = out;
  if (out.stop_issued) {
    StopEvent ev;
    ev.record = s_.supervisor.LastStop();
    ev.plan_time_us = clock_us_ ? clock_us_() - t0 : 0;
    s_.metrics.last_stop_fallback = ev.record.kind == "fallback";
    s_.metrics.summary.stops.push_back(ev);
  }
  AccountStop(out.stop_issued);
  s_.last_tracking = out.track;
  return out;
}

void Trial::Actuate(const safety::SupervisorOutput& out) {
  const std::array<double, 4> omega_cmd =
      out.track ? TrackingStep(config_.vehicle, out.reference, s_.body, &s_.ctrl)
                : VelocityStep(config_.vehicle, out.velocity, s_.body, dt_, &s_.ctrl);
  StepRotors(config_.vehicle, omega_cmd, dt_, &s_.rotors);
  physics_.Step(s_.rotors, dt_);
  ++s_.step;
  s_.t = s_.step * dt_;
}

void Trial::Estimate() {
  // Exact position, velocity and attitude; acceleration from the velocity change over the
  // step (exact for the integrator), jerk low-passed from its change.
  const Eigen::Vector3d a = (s_.body.v_W - s_.prev_v) / dt_;
  const Eigen::Vector3d j_raw = (a - s_.prev_a) / dt_;
  s_.vstate.j_W = s_.vstate.j_W + 0.2 * (j_raw - s_.vstate.j_W);
  s_.prev_v = s_.body.v_W;
  s_.prev_a = a;
  s_.vstate.p_W = s_.body.p_W;
  s_.vstate.v_W = s_.body.v_W;
  s_.vstate.a_W = a;
  s_.vstate.yaw = YawOf(s_.body.q_WB);
  s_.vstate.yaw_rate = (s_.body.q_WB * s_.body.w_B).z();
}

void Trial::Measure(bool tracked, const Eigen::Vector3d& p_prev) {
  // Metrics from the true world.
  const double speed = s_.body.v_W.norm();
  const double step_distance = (s_.body.p_W - p_prev).norm();
  s_.metrics.summary.distance_flown_m += step_distance;
  if (!tracked) {  // the pilot's (possibly limited) command flew this step
    s_.metrics.controlled_time += dt_;
    s_.metrics.controlled_distance += step_distance;
  } else {
    s_.metrics.summary.intervention_time_s += dt_;
  }
  s_.metrics.summary.max_speed_mps = std::max(s_.metrics.summary.max_speed_mps, speed);
  s_.metrics.obstacle_distance = index_.NearestDistance(s_.body.p_W);
  if (std::isfinite(s_.metrics.obstacle_distance)) {
    s_.metrics.dist_sum += s_.metrics.obstacle_distance;
    ++s_.metrics.dist_n;
    s_.metrics.summary.min_obstacle_distance_m = std::min(s_.metrics.summary.min_obstacle_distance_m, s_.metrics.obstacle_distance);
  }
}

void Trial::Judge() {
  // Collision, bounds, goal, time: the first that holds ends the trial.
  const Contact c = physics_.FirstContact();
  if (c.touching) {
    s_.metrics.summary.collided = true;
    s_.metrics.summary.collision = {s_.t, c.p_W, c.object};
    if (s_.method == safety::Method::kOn || s_.method == safety::Method::kBrake) {
      if (s_.supervisor.state() == safety::SupervisorState::kStopping)
        s_.metrics.summary.failure_mode = s_.metrics.last_stop_fallback ? "collision during a fallback stop"
                                                    : "collision while stopping";
      else
        s_.metrics.summary.failure_mode = "collision in free flight";
    } else {
      s_.metrics.summary.failure_mode = "collision";
    }
    Finish("collision");
  } else if (!config_.world.InBounds(s_.body.p_W)) {
    Finish("out_of_bounds");
  } else if ((s_.body.p_W - config_.world.goal_W).norm() <= config_.world.goal_radius) {
    Finish("success");
  } else if (s_.t >= config_.max_time - 1e-9) {
    s_.metrics.summary.failure_mode = s_.supervisor.state() == safety::SupervisorState::kMonitoring
                                ? "timeout in flight"
                                : "timeout while held by the safety module";
    Finish("timeout");
  }
}

// Books this control step's phase against the stop in progress (the stop's cost).
void Trial::AccountStop(bool stop_issued) {
  const safety::Phase ph = s_.supervisor.phase();
  std::vector<StopEvent>& stops = s_.metrics.summary.stops;
  if (stop_issued && stops.size() >= 2) {
    const double h = stops[stops.size() - 2].cost.handback_t;
    stops.back().cost.since_handback_s = s_.t - h;  // NaN when it was never handed back
    stops.back().cost.restop = std::isfinite(h) && s_.t - h < 2.0 + 1e-9;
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
        if (s_.metrics.last_phase != safety::Phase::kRefused) ++c.refusals;
        break;
      case safety::Phase::kHandBack: c.handback_t = s_.t; break;
    }
  }
  s_.metrics.last_phase = ph;
}

void Trial::RunToEnd() {
  while (!s_.done) Step();
}

void Trial::Log() {
  TrajectoryRow r;
  r.t = s_.t;
  r.p = s_.body.p_W;
  r.v = s_.body.v_W;
  r.yaw = s_.vstate.yaw;
  r.state = s_.supervisor.state();
  r.c_stop_min = s_.supervisor.diagnostics().c_stop_min;
  r.c_stop_distance = s_.supervisor.diagnostics().c_stop_distance;
  r.c_stop_angle = s_.supervisor.diagnostics().c_stop_angle;
  r.c_stop_point_z = s_.supervisor.diagnostics().c_stop_point_W.z();
  r.obstacle_distance = s_.metrics.obstacle_distance;
  r.cmd = s_.pilot_cmd;
  s_.metrics.rows.push_back(r);
}

namespace {
// The summary's figures that are sums until the end: as they stand at time t.
void FinishFigures(const TrialMetrics& m, double t, const std::string& outcome, TrialSummary* s) {
  s->outcome = outcome;
  s->time_s = t;
  s->mean_speed_mps = t > 0 ? s->distance_flown_m / t : 0;
  s->controlled_mean_speed_mps = m.controlled_time > 0 ? m.controlled_distance / m.controlled_time : 0;
  s->mean_obstacle_distance_m = m.dist_n ? m.dist_sum / m.dist_n : 0;
  if (!std::isfinite(s->min_obstacle_distance_m)) s->min_obstacle_distance_m = 0;
}
}  // namespace

void Trial::Finish(const std::string& outcome) {
  s_.done = true;
  FinishFigures(s_.metrics, s_.t, outcome, &s_.metrics.summary);
}

TrialSummary Trial::SummarySoFar() const {
  if (s_.done) return s_.metrics.summary;
  TrialSummary s = s_.metrics.summary;
  FinishFigures(s_.metrics, s_.t, "timeout", &s);
  return s;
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
