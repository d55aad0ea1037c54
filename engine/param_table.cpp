#include "engine/param_table.h"

#include "engine/number.h"

#include "engine/errors.h"
#include "engine/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>

namespace skystop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
ParamType TypeOf() {
  if constexpr (std::is_same_v<T, double>) return ParamType::kNumber;
  else if constexpr (std::is_same_v<T, int>) return ParamType::kInteger;
  else if constexpr (std::is_same_v<T, bool>) return ParamType::kBool;
  else if constexpr (std::is_same_v<T, uint64_t>) return ParamType::kUnsigned;
  else if constexpr (std::is_same_v<T, Eigen::Vector3d>) return ParamType::kVector3;
  else if constexpr (std::is_same_v<T, std::array<int, 4>>) return ParamType::kIntList4;
  else {
    static_assert(std::is_same_v<T, std::array<double, 4>>, "unsupported parameter type");
    return ParamType::kNumberList4;
  }
}

template <typename T>
ParamDecl Make(const char* section, const char* key, std::function<void*(void*)> field,
               const char* unit, double lo, double hi, const char* meaning) {
  ParamDecl d;
  d.section = section;
  d.key = key;
  d.type = TypeOf<T>();
  d.unit = unit;
  d.lo = lo;
  d.hi = hi;
  d.meaning = meaning;
  d.field = std::move(field);
  return d;
}

// A row: P(Struct, "section", "file.key", member expression, unit, lo, hi, meaning).
#define SKYSTOP_P(S, section, key, expr, unit, lo, hi, meaning)                               \
  Make<std::decay_t<decltype(std::declval<S&>().expr)>>(                                      \
      section, key, [](void* o) -> void* { return &static_cast<S*>(o)->expr; }, unit, lo, hi, \
      meaning)

ParamDecl Open(ParamDecl d) { d.lo_open = true; return d; }
ParamDecl Degrees(ParamDecl d) {
  d.scale_mul = M_PI;
  d.scale_div = 180.0;
  return d;
}
ParamDecl Derived(ParamDecl d, const char* from) { d.derived = from; return d; }
/// Starts a group of keys in the written file, under this comment.
ParamDecl Heading(const char* heading, ParamDecl d) { d.heading = heading; return d; }

std::vector<ParamDecl> BuildTable() {
  // Long (196 lines) because: it is the parameter table itself, one declaration per parameter with
  // its unit and range: split, the one home of every parameter would be scattered.
  using V = VehicleParams;
  using N = SensorParams;
  using S = safety::SafetyParams;
  using O = OperatorParams;
  std::vector<ParamDecl> t;
  auto add = [&](ParamDecl d) { t.push_back(std::move(d)); };
#define VP(key, expr, unit, lo, hi, m) SKYSTOP_P(V, "vehicle", key, expr, unit, lo, hi, m)
  // ---- vehicle ----
  add(Open(VP("mass", mass, "kg", 1e-6, 1e4, "vehicle mass")));
  add(VP("inertia", inertia, "kg m^2", 1e-8, 1e4, "principal moments of inertia (x, y, z)"));
  add(Open(VP("arm_length", arm_length, "m", 1e-6, 1e4, "centre of mass to rotor axis")));
  add(Open(VP("rotor_radius", rotor_radius, "m", 1e-6, 1e4, "propeller radius")));
  add(Open(VP("body_size_xy", body_size_xy, "m", 1e-6, 1e4, "edge of the central body (collision hull: body + rotor discs)")));
  add(Open(VP("body_height", body_height, "m", 1e-6, 1e4, "height of the central body")));
  add(Open(VP("rotor_height", rotor_height, "m", 1e-6, 1e4, "rotor disc thickness in the collision hull")));
  add(VP("rotor_z", rotor_z, "m", -10, 10, "rotor plane above the centre of mass"));
  add(Open(VP("thrust_to_weight", thrust_to_weight, "", 1.05, 100, "all rotors' thrust at max_rotor_speed over weight")));
  add(Open(VP("max_rotor_speed", max_rotor_speed, "rad/s", 1e-6, 1e5, "rotor speed at saturation")));
  add(VP("min_rotor_speed", min_rotor_speed, "rad/s", 0, 1e5, "idle rotor speed (below max_rotor_speed)"));
  add(VP("drag_torque_ratio", drag_torque_ratio, "m", 0, 10, "rotor drag torque over thrust"));
  add(Open(VP("motor_time_constant", motor_time_constant, "s", 1e-6, 10, "first-order motor response")));
  add(VP("linear_drag", linear_drag, "N s/m", 0, 1e4, "air drag per m/s along body x, y, z"));
  add(VP("physics_rate_hz", physics_rate_hz, "Hz", 250, 5000, "fixed physics and control rate"));
  add(Open(VP("control.kp_pos", control.kp_pos, "1/s^2", 1e-6, 1e4, "position gain")));
  add(Open(VP("control.kv_vel", control.kv_vel, "1/s", 1e-6, 1e4, "velocity gain")));
  add(Open(VP("control.att_bandwidth", control.att_bandwidth, "rad/s", 1e-6, 1e4, "roll and pitch natural frequency")));
  add(Open(VP("control.yaw_bandwidth", control.yaw_bandwidth, "rad/s", 1e-6, 1e4, "yaw natural frequency")));
  add(Open(VP("control.att_damping", control.att_damping, "", 1e-6, 1e4, "attitude damping ratio")));
  add(Open(Degrees(VP("control.max_tilt_deg", control.max_tilt, "deg", 0, 85, "thrust tilt limit"))));
  add(Open(VP("control.max_speed", control.max_speed, "m/s", 1e-6, 1e4, "envelope on any velocity command")));
  add(Open(VP("control.max_accel_xy", control.max_accel_xy, "m/s^2", 1e-6, 1e4, "velocity-mode horizontal acceleration limit")));
  add(Open(VP("control.max_accel_z", control.max_accel_z, "m/s^2", 1e-6, 1e4, "velocity-mode vertical acceleration limit")));
  add(Open(VP("control.velocity_time_constant", control.velocity_time_constant, "s", 1e-6, 1e4, "velocity-mode reference lag")));
  add(Open(Degrees(VP("control.max_yaw_rate_deg", control.max_yaw_rate, "deg/s", 0, 3600, "envelope on any yaw-rate command"))));
  add(Open(VP("control.leash", control.leash, "m", 1e-6, 1e4, "largest position-reference lead in velocity mode")));
  add(Open(VP("teleop.forward_speed", teleop.forward_speed, "m/s", 0, 100, "full stick forward")));
  add(Open(VP("teleop.lateral_speed", teleop.lateral_speed, "m/s", 0, 100, "full stick sideways")));
  add(Open(VP("teleop.vertical_speed", teleop.vertical_speed, "m/s", 0, 100, "full stick up or down")));
  add(Open(Degrees(VP("teleop.yaw_rate_deg", teleop.yaw_rate, "deg/s", 0, 3600, "full yaw stick"))));
#undef VP
#define NP(key, expr, unit, lo, hi, m) SKYSTOP_P(N, "sensor", key, expr, unit, lo, hi, m)
  // ---- sensor ----
  add(NP("rays", rays, "", 1, 200000, "rays per scan, on a Fibonacci sphere"));
  add(NP("elevation_min_deg", elevation_min_deg, "deg", -90, 90, "rays below this elevation are dropped"));
  add(NP("elevation_max_deg", elevation_max_deg, "deg", -90, 90, "rays above this elevation are dropped (above elevation_min_deg)"));
  add(Open(NP("range", range, "m", 0, 1000, "maximum range")));
  add(NP("min_range", min_range, "m", 0, 1000, "returns closer than this are discarded (below range)"));
  add(Open(NP("rate_hz", rate_hz, "Hz", 0, 250, "scans per second (at most the control rate)")));
  add(NP("range_noise", range_noise, "m", 0, 10, "standard deviation of the range error"));
  add(NP("dropout", dropout, "", 0, 0.999, "probability that a ray returns nothing"));
  add(NP("map_resolution", map_resolution, "m", 0.02, 1, "observed-map cell edge"));
  add(Open(NP("carve_range", carve_range, "m", 0, 1000, "free space is carved along rays up to here")));
  add(NP("eager_octree", eager_octree, "", 0, 1, "update the OctoMap at every scan (slow) instead of on demand"));
#undef NP
#define SP(key, unit, lo, hi, m) SKYSTOP_P(S, "safety", #key, key, unit, lo, hi, m)
  // ---- safety: monitor ----
  add(Heading("Monitor: C_stop = w1 |r| - w2 |v| + w3 acos(proj); stop when any C_stop < beta",
              Open(SP(w1, "1/m", 0, 100, "C_stop weight of the distance |r| to an observed point (paper)"))));
  add(SP(w2, "s/m", 0, 100, "C_stop weight of the speed |v| (paper)"));
  add(SP(w3, "1/rad", 0, 100, "C_stop weight of the angle acos(proj) (paper)"));
  add(SP(beta, "", 0, 100, "stop when C_stop < beta (paper)"));
  add(SP(speed_floor, "m/s", 0, 10, "below this speed C_stop and always-stop say nothing (the sweep still runs)"));
  add(SP(search_radius, "m", 1e-3, 100, "cap on the monitor's query radius (the exact trigger bound below it)"));
  add(SP(k, "", 0, 1000000, "most points evaluated, nearest first; 0 = every point in the radius"));
  add(SP(always_stop_distance, "m", 0, 100, "a point ahead closer than this always stops"));
  add(SP(always_stop_min_proj, "", -1, 1, "the always-stop rule looks at points with proj >= this"));
  add(SP(always_stop_min_speed, "m/s", 0, 100, "the always-stop rule needs at least this speed"));
  add(SP(always_stop_on_path_only, "", 0, 1, "the always-stop rule counts only points on the swept path"));
  add(Heading("Swept-path trigger (ours, beside C_stop) and the hand-back rule",
              SP(path_trigger, "", 0, 1, "also stop when the hull swept along the velocity would touch a point")));
  add(Open(SP(path_decel, "m/s^2", 0, 1000, "deceleration the swept path's stopping distance assumes")));
  add(SP(path_reaction, "s", 0, 10, "distance lost before a stop bites = this x speed"));
  add(SP(path_buffer, "m", 0, 10, "added to the stopping distance (or path_buffer_time x speed if less)"));
  add(SP(path_buffer_time, "s", 0, 100, "see path_buffer"));
  add(SP(path_approach, "m", 0, 1, "a point counts when the path passes it this much closer than now"));
  add(SP(path_approach_ratio, "", 0, 1, "... or by this fraction of the path's length, when that is less"));
  add(SP(handback_horizon, "s", 0, 60, "the hand-back sweeps this much commanded motion beyond its stop"));
  add(SP(handback_resume_speed, "", 0, 1, "judge a hand-back command at the speed the stop interrupted"));
  add(SP(envelope_range, "m", 0, 1000, "speed envelope: stopping distance + hull fits in this; 0 = none"));
  // ---- safety: escape grid ----
  add(Heading("Escape grid, its cost C_escape = q_weight q - d_weight min(d, d_reference), and the strata",
              SP(grid_spacing, "m", 0.01, 10, "spacing of escape-grid points")));
  add(Open(SP(grid_decel, "m/s^2", 0, 1000, "nominal deceleration sizing the grid: |v|^2 / (2 grid_decel)")));
  add(SP(grid_margin, "m", 0, 100, "added to the grid's nominal stopping distance"));
  add(SP(grid_extent_max, "m", 1e-3, 50, "cap on the grid's horizontal half-extent"));
  add(SP(grid_z_half_extent, "m", 0, 20, "the grid's vertical half-extent"));
  add(SP(grid_discard_behind, "", 0, 1, "drop grid points behind the vehicle"));
  add(SP(grid_behind_min_speed, "m/s", 0, 100, "below this speed no point is dropped for being behind"));
  add(SP(escape_q_weight, "1/m", 0, 100, "C_escape weight of q, the distance to the velocity line"));
  add(SP(escape_d_weight, "1/m", 0, 100, "C_escape weight of the clearance d (lowers the cost)"));
  add(SP(escape_d_reference, "m", 0, 100, "clearance beyond this earns nothing more"));
  add(SP(escape_f_weight, "1/m", 0, 100, "C_escape weight of the free run ahead of the point; 0 = the paper's cost"));
  add(SP(escape_f_reference, "m", 0, 20, "a free run beyond this earns nothing more"));
  add(SP(stratum_samples, "", 0, 100000, "samples drawn per cost-rank stratum, best first (paper)"));
  add(SP(stratum_fractions, "", 0, 1, "fraction of the ranked list in each stratum; sum 1 (paper)"));
  // ---- safety: stop trajectory ----
  add(Heading("Stop trajectory: feasibility, collision checks, durations, fallback",
              Open(SP(a_max, "m/s^2", 0, 1000, "bound on |a| over a stop trajectory (paper)"))));
  add(SP(j_max, "m/s^3", 0, 1e5, "bound on |jerk| over a stop trajectory; 0 = none"));
  add(Derived(SP(max_thrust_accel, "m/s^2", 0, 1e4, "bound on |a + g e_z|"), "0.9 x vehicle thrust / mass"));
  add(Derived(SP(gravity, "m/s^2", 0, 100, "gravity"), "the physics' 9.81"));
  add(Derived(SP(min_thrust_accel, "m/s^2", 0, 1e4, "floor on the vertical thrust component"), "0.3 g (the controller floors it at 0.2 g)"));
  add(Derived(SP(max_tilt, "rad", 0.01, M_PI / 2, "tilt limit of a stop plan"), "0.9 x vehicle control.max_tilt_deg"));
  add(Derived(SP(vehicle_radius, "m", 0, 100, "the hull's radius"), "vehicle arm_length + rotor_radius"));
  add(SP(collision_margin, "m", 0, 10, "added to the vehicle radius for every clearance check"));
  add(SP(check_spacing, "m", 1e-3, 10, "arc length between collision-check samples"));
  add(SP(feasibility_samples, "", 2, 100000, "time samples for the |a|, jerk and thrust checks"));
  add(Open(SP(duration_nominal_factor, "", 0, 100, "T0 = this x |e - x| / |v|")));
  add(SP(duration_ratio, "", 1, 100, "ratio between rungs of the duration ladder"));
  add(SP(duration_steps, "", 1, 1000, "rungs of the duration ladder"));
  add(SP(duration_refine, "", 0, 30, "bisection steps below the first feasible rung; 0 = the rung"));
  add(SP(plan_from_jerk, "", 0, 1, "start stop polynomials from the estimated jerk (else zero jerk)"));
  add(Open(SP(duration_min, "s", 0, 1e6, "shortest stop duration")));
  add(SP(duration_max, "s", 0, 1e6, "longest stop duration (at least duration_min)"));
  add(Open(SP(fallback_duration_min, "s", 0, 1e6, "shortest straight-brake fallback")));
  add(SP(fallback_duration_max, "s", 0, 1e6, "longest straight-brake fallback (at least its min)"));
  add(SP(fallback_steps, "", 1, 1000, "fallback durations tried, geometric over [min, max]"));
  add(Heading("Hand-back", SP(neutral_threshold, "m/s", 0, 100, "a command below this counts as centred sticks")));
  // ---- safety: limiter baseline ----
  add(Heading("Limiter baseline (PX4 Collision Prevention style) and the sampling seed",
              Open(SP(limiter_max_accel, "m/s^2", 0, 1000, "limiter's assumed braking deceleration"))));
  add(Open(SP(limiter_max_jerk, "m/s^3", 0, 1e5, "limiter's assumed braking jerk")));
  add(SP(limiter_delay, "s", 0, 10, "distance lost to delay = this x approach speed"));
  add(SP(limiter_extra_distance, "m", 0, 100, "kept beyond the vehicle radius + collision_margin"));
  add(SP(limiter_range, "m", 1e-3, 100, "largest obstacle distance the limiter considers"));
  add(SP(limiter_azimuth_bins, "", 4, 3600, "horizontal direction bins (PX4: 72)"));
  add(SP(limiter_slab_half_height, "m", 0, 100, "|dz| up to this counts as a horizontal obstacle"));
  add(SP(limiter_column_radius, "m", 0, 100, "horizontal distance up to this counts as above or below"));
  add(SP(seed, "", 0, 1.8446744073709552e19, "seeds the stratified sampling (mixed with the stop's index)"));
#undef SP
#define OP(key, unit, lo, hi, m) SKYSTOP_P(O, "operator", #key, key, unit, lo, hi, m)
  // ---- operator model ----
  add(Open(OP(speed, "m/s", 0, 20, "cruise speed (capped at full stick forward)")));
  add(OP(reaction_time, "s", 0, 2, "delay from what it sees to its sticks"));
  add(Open(OP(lookahead, "m", 0, 50, "how far ahead it notices obstacles (mean)")));
  add(OP(lookahead_spread, "m", 0, 50, "per-seed variation of lookahead (uniform +-)"));
  add(OP(margin, "m", -1, 5, "clearance it aims for beyond the vehicle's radius (mean)"));
  add(OP(margin_spread, "m", 0, 5, "per-seed variation of margin (uniform +-)"));
  add(OP(dodge_gain, "m/s", 0, 20, "lateral stick at full urgency"));
  add(OP(yaw_gain, "1/s", 0, 50, "yaw rate per radian of heading error"));
  add(OP(stick_noise, "m/s", 0, 20, "correlated stick noise on the lateral stick (forward and yaw: times noise_forward_scale, noise_yaw_scale)"));
  add(Open(OP(noise_time, "s", 0, 60, "correlation time of the stick noise")));
  add(OP(caution_after_stop, "", 0, 1, "speed factor for caution_time after a stop (1: none)"));
  add(OP(caution_time, "s", 0, 600, "see caution_after_stop"));
  add(OP(commit_time, "s", 0, 600, "time it keeps its escape heading after a hand-back"));
  add(OP(turn_anticipation, "m", 0, 100, "distance before a route point where it slows for the turn"));
  // Behaviour constants: the calibration above left them as they are (tests/engine/operator_test.cpp).
  add(Heading("Behaviour constants (not calibrated; each has a unit test)",
              Open(OP(think_period, "s", 0, 1, "time between decisions (25 Hz)"))));
  add(OP(climb_gain, "1/s", 0, 50, "vertical stick per metre below the target height"));
  add(OP(route_reach, "m", 0, 100, "horizontal distance at which a route point counts as passed"));
  add(OP(lookahead_min, "m", 0, 50, "floor of the per-seed lookahead"));
  add(Open(OP(speed_factor_min, "", 0, 10, "per-seed cruise speed factor, drawn in [min, max]")));
  add(Open(OP(speed_factor_max, "", 0, 10, "see speed_factor_min")));
  add(OP(moving_speed, "m/s", 0, 20, "above this it dodges along its motion, below along its heading"));
  add(Open(OP(dodge_probe_start, "m", 0, 50, "dodging: first probe point along the motion")));
  add(Open(OP(dodge_probe_step, "m", 0, 50, "dodging: distance between probe points")));
  add(OP(dodge_probe_near, "m", 0, 50, "dodging: first side probe beside the blocked point"));
  add(OP(dodge_probe_far, "m", 0, 50, "dodging: second side probe"));
  add(OP(dodge_heading_bias, "rad", 0, 3.2, "dodging: heading towards the free side at full urgency"));
  add(OP(dodge_side_probe, "m", 0, 50, "dodging: distance to the dodge side where it checks its own room"));
  add(Open(OP(dodge_room_scale, "m", 0, 50, "dodging: room beyond its margin for a full lateral stick")));
  add(OP(recovery_yaw_boost, "", 0, 20, "after a stop: yaw gain factor while held"));
  add(OP(recovery_align, "rad", 0, 3.2, "after a stop: heading error that counts as aligned"));
  add(OP(recovery_speed_fraction, "", 0, 1, "after a stop: fraction of speed pushed along the escape heading"));
  add(OP(recovery_give_up, "s", 0, 600, "after a stop: aligned but still held this long, it looks elsewhere"));
  add(OP(recovery_search_step, "deg", 0, 180, "after a stop: angle between the headings it considers"));
  add(OP(recovery_search_steps, "", 0, 360, "after a stop: headings considered each side of the target direction"));
  add(OP(recovery_extra_clearance, "m", 0, 5, "after a stop: clearance beyond its margin a heading must show"));
  add(OP(recovery_turnaround_step, "rad", 0, 3.2, "after a stop, nothing clear: turn around, this much off per retry"));
  add(OP(turn_speed_floor, "", 0, 1, "lowest speed factor for a large heading error"));
  add(OP(route_turn_min_speed, "m/s", 0, 20, "speed at the sharpest route turn"));
  add(OP(route_turn_slowdown, "", 0, 1, "speed cut at a right-angle route turn (fraction)"));
  add(OP(goal_approach_speed, "m/s", 0, 20, "speed at the goal (speed <= this + gain x distance)"));
  add(OP(goal_approach_gain, "1/s", 0, 50, "see goal_approach_speed"));
  add(Open(OP(goal_focus_distance, "m", 0, 100, "from the goal, where it starts to steady the sticks")));
  add(OP(goal_drift_gain, "1/s", 0, 50, "lateral stick against sideways drift near the goal"));
  add(OP(noise_forward_scale, "", 0, 10, "forward stick noise, as a fraction of stick_noise"));
  add(OP(noise_yaw_scale, "1/m", 0, 10, "yaw stick noise: rad/s per m/s of stick_noise"));
#undef OP
  using F = Faults;
#define FP(key, expr, unit, lo, hi, m) SKYSTOP_P(F, "fault", key, expr, unit, lo, hi, m)
  // ---- faults (--fault NAME=VALUE; engine/faults.h says what each does) ----
  add(FP("sensor.dropout", sensor_dropout, "", 0, 0.99, "extra probability that a ray returns nothing"));
  add(FP("sensor.noise", sensor_noise, "m", 0, 10, "extra range noise (standard deviation)"));
  add(FP("map.latency", map_latency, "s", 0, 10, "each scan reaches the observed map this late"));
  add(FP("state.noise", state_noise, "m", 0, 10, "noise on the position (m) and velocity (m/s) the safety module sees"));
  add(FP("state.bias", state_bias, "m", 0, 10, "constant horizontal position bias of that estimate"));
  add(FP("rotor.efficiency", rotor_efficiency, "", 0, 1, "thrust factor of rotor 0 (front left)"));
  add(FP("rotor.fail_at", rotor_fail_at, "s", 0, 1e9, "rotor 0 gives no thrust from this time on (default: never)"));
  add(FP("wind.speed", wind_speed, "m/s", 0, 30, "steady horizontal wind, direction from the seed"));
  add(FP("wind.gust", wind_gust, "m/s", 0, 30, "gusts: standard deviation per horizontal axis, 2 s correlation"));
  add(FP("gamepad.unplug_at", gamepad_unplug_at, "s", 0, 1e9, "the pilot's sticks are neutral from this time on (default: never)"));
#undef FP
  return t;
}
#undef SKYSTOP_P

// The section structs at their defaults (the initialisers are the defaults; the safety
// module's derived values as every trial derives them, from the default vehicle).
const void* DefaultStruct(const std::string& section) {
  static const VehicleParams v;
  static const SensorParams n;
  static const safety::SafetyParams s = [] {
    safety::SafetyParams p;
    DeriveSafetyFromVehicle(VehicleParams{}, &p);
    return p;
  }();
  static const OperatorParams o;
  static const Faults f;
  if (section == "fault") return &f;
  if (section == "vehicle") return &v;
  if (section == "sensor") return &n;
  if (section == "safety") return &s;
  SKYSTOP_CHECK(section == "operator");
  return &o;
}

std::string Num(double x) {
  if (x == kInf) return "inf";
  if (x == -kInf) return "-inf";
  // The shortest text that reads back exactly, without an exponent for everyday magnitudes.
  const bool plain = x == 0 || (std::abs(x) >= 1e-4 && std::abs(x) < 1e15);
  char b[40];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(b, sizeof b, "%.*g", prec, x);
    if (std::strtod(b, nullptr) == x && (!plain || std::strchr(b, 'e') == nullptr)) return b;
  }
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// The file value (stored value unscaled), shortest text that reads back to the same stored
// value where the scale allows.
std::string FileNum(const ParamDecl& d, double stored) {
  if (d.scale_mul == 1 && d.scale_div == 1) return Num(stored);
  const double file = stored * d.scale_div / d.scale_mul;
  char b[40];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(b, sizeof b, "%.*g", prec, file);
    if (std::strtod(b, nullptr) * d.scale_mul / d.scale_div == stored && std::strchr(b, 'e') == nullptr)
      return b;
  }
  return Num(file);
}

void* Field(const ParamDecl& d, void* obj) { return d.field(obj); }
const void* Field(const ParamDecl& d, const void* obj) { return d.field(const_cast<void*>(obj)); }

std::string Describe(const YAML::Node& n) { return DescribeNode(n); }

bool ParseNumber(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  return ParseDecimal(n.Scalar(), out, true);  // inf only where the range allows it (InRange)
}

bool InRange(const ParamDecl& d, double v) {
  return !std::isnan(v) && (std::isfinite(v) || d.hi == kInf) && (d.lo_open ? v > d.lo : v >= d.lo) && v <= d.hi;
}

// Where a value came from, for messages: a file and line, or an override.
struct Origin {
  std::string file;
  int line = 0;
};

[[noreturn]] void Fail(const Origin& o, const std::string& field, const std::string& what) {
  throw InputError(InputMessage(o.file, o.line, field, what));
}

// Reads one value (a YAML node) into the field; throws naming the origin and field.
void SetValue(const ParamDecl& d, const YAML::Node& n, const Origin& o, const std::string& field,
              void* obj) {
  void* f = Field(d, obj);
  const std::string bad = "expected " + d.Expected() + ", got " + Describe(n);
  auto number = [&](const YAML::Node& e, double* v) {
    if (!ParseNumber(e, v) || !InRange(d, *v)) Fail(o, field, bad);
  };
  auto integer = [&](const YAML::Node& e, int* v) {
    double x = 0;
    if (!ParseNumber(e, &x) || x != std::floor(x) || !InRange(d, x)) Fail(o, field, bad);
    *v = static_cast<int>(x);
  };
  auto list = [&](int size) {
    if (!n.IsSequence() || static_cast<int>(n.size()) != size) Fail(o, field, bad);
  };
  switch (d.type) {
    case ParamType::kNumber: {
      double v = 0;
      number(n, &v);
      *static_cast<double*>(f) = (d.scale_mul == 1 && d.scale_div == 1) ? v : v * d.scale_mul / d.scale_div;
      break;
    }
    case ParamType::kInteger: integer(n, static_cast<int*>(f)); break;
    case ParamType::kBool: {
      const std::string s = n.IsScalar() ? n.Scalar() : "";
      if (s == "true" || s == "True") *static_cast<bool*>(f) = true;
      else if (s == "false" || s == "False") *static_cast<bool*>(f) = false;
      else Fail(o, field, bad);
      break;
    }
    case ParamType::kUnsigned: {
      const std::string s = n.IsScalar() ? n.Scalar() : "";
      if (s.empty() || s.size() > 20 || s.find_first_not_of("0123456789") != std::string::npos)
        Fail(o, field, bad);
      errno = 0;
      const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
      if (errno == ERANGE) Fail(o, field, bad);
      *static_cast<uint64_t*>(f) = v;
      break;
    }
    case ParamType::kVector3: {
      list(3);
      Eigen::Vector3d v;
      for (int i = 0; i < 3; ++i) number(n[i], &v[i]);
      *static_cast<Eigen::Vector3d*>(f) = v;
      break;
    }
    case ParamType::kIntList4: {
      list(4);
      std::array<int, 4> v;
      for (int i = 0; i < 4; ++i) integer(n[i], &v[i]);
      *static_cast<std::array<int, 4>*>(f) = v;
      break;
    }
    case ParamType::kNumberList4: {
      list(4);
      std::array<double, 4> v;
      for (int i = 0; i < 4; ++i) number(n[i], &v[i]);
      *static_cast<std::array<double, 4>*>(f) = v;
      break;
    }
  }
}

// The checks between fields, after every value is in: {key, what} of the first failure.
std::pair<std::string, std::string> CrossCheck(const std::string& section, const void* obj) {
  if (section == "vehicle") {
    const auto& v = *static_cast<const VehicleParams*>(obj);
    if (v.min_rotor_speed >= v.max_rotor_speed)
      return {"min_rotor_speed", "expected less than max_rotor_speed (" + Num(v.max_rotor_speed) + ")"};
  } else if (section == "sensor") {
    const auto& n = *static_cast<const SensorParams*>(obj);
    if (n.elevation_min_deg >= n.elevation_max_deg)
      return {"elevation_max_deg", "expected more than elevation_min_deg (" + Num(n.elevation_min_deg) + ")"};
    if (n.min_range >= n.range) return {"min_range", "expected less than range (" + Num(n.range) + ")"};
  } else if (section == "safety") {
    const auto& s = *static_cast<const safety::SafetyParams*>(obj);
    int samples = 0;
    double fractions = 0;
    for (int i = 0; i < 4; ++i) {
      samples += s.stratum_samples[i];
      fractions += s.stratum_fractions[i];
    }
    if (samples < 1) return {"stratum_samples", "expected at least one sample in all (their sum >= 1)"};
    if (std::abs(fractions - 1.0) > 1e-6)
      return {"stratum_fractions", "expected fractions that sum to 1, got a sum of " + Num(fractions)};
    if (s.duration_max < s.duration_min)
      return {"duration_max", "expected at least duration_min (" + Num(s.duration_min) + ")"};
    if (s.fallback_duration_max < s.fallback_duration_min)
      return {"fallback_duration_max",
              "expected at least fallback_duration_min (" + Num(s.fallback_duration_min) + ")"};
  }
  return {};
}

std::string Suggest(const std::string& section, const std::string& key) {
  std::vector<std::string> keys;
  for (const ParamDecl& d : ParamTable())
    if (d.section == section && d.derived.empty()) keys.push_back(d.key);
  return DidYouMean(key, keys);
}

// Reads a section's mapping (recursing into nested maps like `control:`) into obj.
void ReadMap(const std::string& section, const YAML::Node& map, const std::string& file,
             const std::string& prefix, const std::vector<std::string>& extra, void* obj,
             std::map<std::string, Origin>* origins) {
  for (const auto& kv : map) {
    const std::string key = prefix + kv.first.Scalar();  // plain keys: YamlReader::LoadDocument
    const Origin at{file, kv.first.Mark().line + 1};
    if (prefix.empty() && std::find(extra.begin(), extra.end(), key) != extra.end()) continue;
    const ParamDecl* d = FindParam(section, key);
    if (d == nullptr && kv.second.IsMap()) {
      bool group = false;
      for (const ParamDecl& e : ParamTable())
        group |= e.section == section && e.key.rfind(key + ".", 0) == 0;
      if (group) {
        ReadMap(section, kv.second, file, key + ".", extra, obj, origins);
        continue;
      }
    }
    if (d == nullptr)
      Fail(at, key, "unknown " + section + " parameter" + Suggest(section, key) +
                        " (`skystop params` lists them)");
    if (!d->derived.empty())
      Fail(at, key, "derived, not set in a file: it is " + d->derived);
    SetValue(*d, kv.second, at, key, obj);
    (*origins)[key] = at;
  }
}

void LoadSection(const std::string& section, const YAML::Node& root, const std::string& file,
                 const std::vector<std::string>& extra, const std::vector<Override>& overrides,
                 void* obj) {
  std::map<std::string, Origin> origins;
  if (!root.IsNull() && root.IsDefined()) {
    if (!root.IsMap())
      Fail({file, root.Mark().line + 1}, "", "expected a mapping of " + section + " parameters, got " + Describe(root));
    ReadMap(section, root, file, "", extra, obj, &origins);
  }
  for (const Override& o : overrides) {
    if (o.section != section) continue;
    const ParamDecl* d = FindParam(o.section, o.key);
    SKYSTOP_CHECK(d != nullptr);  // ParseOverrides validated it
    const Origin at{"--set " + o.Text(), 0};
    SetValue(*d, YamlReader::LoadText(o.value, at.file), at, d->Name(), obj);
    origins[o.key] = at;
  }
  const auto [key, what] = CrossCheck(section, obj);
  if (!key.empty()) {
    auto it = origins.find(key);
    const Origin at = it != origins.end() ? it->second : Origin{file, 0};
    Fail(at, it != origins.end() && it->second.line == 0 ? section + "." + key : key, what);
  }
}

}  // namespace

std::string ParamDecl::Expected() const {
  const std::string u = unit.empty() ? "" : " " + unit;
  const std::string range = (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]";
  switch (type) {
    case ParamType::kNumber: return "a number in " + range + u;
    case ParamType::kInteger: return "an integer in " + range;
    case ParamType::kBool: return "true or false";
    case ParamType::kUnsigned: return "a non-negative integer";
    case ParamType::kVector3: return "a list of 3 numbers, each in " + range + u;
    case ParamType::kIntList4: return "a list of 4 integers, each in " + range;
    case ParamType::kNumberList4: return "a list of 4 numbers, each in " + range + u;
  }
  return "";
}

const std::vector<ParamDecl>& ParamTable() {
  static const std::vector<ParamDecl> table = BuildTable();
  return table;
}

const std::vector<std::string>& ParamSections() {
  static const std::vector<std::string> s = {"vehicle", "sensor", "safety", "operator"};
  return s;
}

const ParamDecl* FindParam(const std::string& section, const std::string& key) {
  for (const ParamDecl& d : ParamTable())
    if (d.section == section && d.key == key) return &d;
  return nullptr;
}

std::vector<Override> ParseOverrides(const std::vector<std::string>& args, const char* flag, bool allow_faults) {
  std::vector<Override> out;
  for (const std::string& given : args) {
    // --fault NAME=VALUE is section "fault" of the table.
    const bool fault_flag = std::string(flag) == "--fault";
    const std::string a = fault_flag ? "fault." + given : given;
    const std::string where = std::string(flag) + " " + given;
    const size_t eq = a.find('=');
    const size_t dot = a.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
      throw InputError(where + ": expected SECTION.KEY=VALUE (e.g. safety.beta=0.25)");
    Override o;
    o.section = a.substr(0, dot);
    o.key = a.substr(dot + 1, eq - dot - 1);
    o.value = a.substr(eq + 1);
    const auto& sections = ParamSections();
    const bool fault = o.section == "fault" && (allow_faults || fault_flag);
    if (!fault && std::find(sections.begin(), sections.end(), o.section) == sections.end())
      throw InputError(where + ": unknown section '" + o.section +
                       "' (expected vehicle, sensor, safety or operator" +
                       (o.section == "fault" ? "; faults are given with --fault NAME=VALUE)" : ")"));
    const ParamDecl* d = FindParam(o.section, o.key);
    if (d == nullptr && fault)
      throw InputError(where + ": unknown fault '" + o.key + "'" + Suggest("fault", o.key) +
                       " (`skystop params --section fault` lists them)");
    if (d == nullptr)
      throw InputError(where + ": unknown " + o.section + " parameter '" + o.key + "'" +
                       Suggest(o.section, o.key) + " (`skystop params` lists them)");
    if (!d->derived.empty())
      throw InputError(where + ": " + d->Name() + " is derived, not set: it is " + d->derived);
    if (o.value.empty()) throw InputError(where + ": expected a value after '='");
    if (std::isspace(static_cast<unsigned char>(o.value.front())) || std::isspace(static_cast<unsigned char>(o.value.back())))
      throw InputError(where + ": expected " + d->Expected() + " with no space around it, got '" + o.value + "'");
    for (const Override& p : out)
      if (p.section == o.section && p.key == o.key)
        throw InputError(where + ": " + d->Name() + " is set twice");
    // The value, checked as a file value would be (into a scratch struct of the section).
    YAML::Node n;
    try {
      n = YamlReader::LoadText(o.value, where);
    } catch (const InputError&) {
      throw InputError(where + ": expected " + d->Expected() + ", got '" + o.value + "'");
    }
    VehicleParams v;
    SensorParams s;
    safety::SafetyParams f;
    OperatorParams op;
    Faults fa;
    void* obj = o.section == "fault" ? static_cast<void*>(&fa)
                : o.section == "vehicle" ? static_cast<void*>(&v)
                : o.section == "sensor" ? static_cast<void*>(&s)
                : o.section == "safety" ? static_cast<void*>(&f)
                                        : static_cast<void*>(&op);
    SetValue(*d, n, Origin{where, 0}, fault ? o.key : d->Name(), obj);
    o.value = ParamValueText(*d, obj);  // canonical: "0.250" -> "0.25"; JSON-compatible
    out.push_back(o);
  }
  return out;
}

std::vector<Override> OverridesOf(const std::vector<Override>& all, const std::string& section) {
  std::vector<Override> out;
  for (const Override& o : all)
    if (o.section == section) out.push_back(o);
  return out;
}

VehicleParams LoadVehicleParams(const std::string& file, const std::vector<Override>& overrides) {
  VehicleParams p;
  LoadSection("vehicle", YamlReader::LoadDocument(file), file, {}, overrides, &p);
  return p;
}

SensorParams LoadSensorParams(const std::string& file, const std::vector<Override>& overrides) {
  SensorParams p;
  LoadSection("sensor", YamlReader::LoadDocument(file), file, {}, overrides, &p);
  // Each in its range is not enough: the work is their product (200000 rays at 250 Hz took
  // 15 s of wall time per simulated second). The product in double, before any use.
  const double rays_per_s = static_cast<double>(p.rays) * p.rate_hz;
  if (!(rays_per_s <= kMaxRaysPerSecond)) {
    std::string from;
    for (const Override& o : overrides)
      if (o.section == "sensor" && (o.key == "rays" || o.key == "rate_hz")) from = " (with --set sensor." + o.key + ")";
    throw InputError(InputMessage(file, 0, "rays x rate_hz",
                                  "expected at most " + Num(kMaxRaysPerSecond) + " rays per second, got " +
                                      std::to_string(p.rays) + " x " + Num(p.rate_hz) + " = " + Num(rays_per_s) + from));
  }
  return p;
}

safety::SafetyParams LoadSafetyParams(const std::string& file, const std::vector<Override>& overrides) {
  safety::SafetyParams p;
  LoadSection("safety", YamlReader::LoadDocument(file), file, {}, overrides, &p);
  return p;
}

OperatorParams ReadOperatorParams(const YAML::Node& root, const std::string& file,
                                  const std::vector<std::string>& extra,
                                  const std::vector<Override>& overrides) {
  OperatorParams p;
  LoadSection("operator", root, file, extra, overrides, &p);
  if (p.speed_factor_min > p.speed_factor_max)
    throw InputError(InputMessage(file, 0, "speed_factor_min",
                                  "expected less than or equal to speed_factor_max (" + Num(p.speed_factor_max) +
                                      "), got " + Num(p.speed_factor_min)));
  return p;
}

Faults LoadFaults(const std::vector<Override>& overrides) {
  Faults f;
  for (const Override& o : overrides) {
    if (o.section != "fault") continue;
    const ParamDecl* d = FindParam(o.section, o.key);
    SKYSTOP_CHECK(d != nullptr);
    const Origin at{"--fault " + o.key + "=" + o.value, 0};
    SetValue(*d, YamlReader::LoadText(o.value, at.file), at, o.key, &f);
  }
  return f;
}

void DeriveSafetyFromVehicle(const VehicleParams& v, safety::SafetyParams* s) {
  // The controller's limits with feedback headroom (safety/README.md).
  s->vehicle_radius = v.Radius();
  s->gravity = 9.81;
  s->max_thrust_accel = 0.9 * v.MaxThrust() / v.mass;
  s->min_thrust_accel = 0.3 * s->gravity;  // the controller floors it at 0.2 g
  s->max_tilt = 0.9 * v.control.max_tilt;
}

std::string ParamValueText(const ParamDecl& d, const void* obj) {
  const void* f = Field(d, obj);
  switch (d.type) {
    case ParamType::kNumber: return FileNum(d, *static_cast<const double*>(f));
    case ParamType::kInteger: return std::to_string(*static_cast<const int*>(f));
    case ParamType::kBool: return *static_cast<const bool*>(f) ? "true" : "false";
    case ParamType::kUnsigned: return std::to_string(*static_cast<const uint64_t*>(f));
    case ParamType::kVector3: {
      const auto& v = *static_cast<const Eigen::Vector3d*>(f);
      return "[" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) + "]";
    }
    case ParamType::kIntList4: {
      const auto& v = *static_cast<const std::array<int, 4>*>(f);
      return "[" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " +
             std::to_string(v[2]) + ", " + std::to_string(v[3]) + "]";
    }
    case ParamType::kNumberList4: {
      const auto& v = *static_cast<const std::array<double, 4>*>(f);
      return "[" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) + ", " + Num(v[3]) + "]";
    }
  }
  return "";
}

std::string ParamDefaultText(const ParamDecl& d) { return ParamValueText(d, DefaultStruct(d.section)); }

namespace {

const char* SectionHeader(const std::string& section) {
  if (section == "vehicle")
    return "# The quadrotor: about 1 kg, 0.31 m across (rotor tip to tip), thrust-to-weight 2.5.\n"
           "# The paper's group flew a 30.6 cm vehicle. SI units; angles in degrees.\n";
  if (section == "sensor")
    return "# The simulated range sensor: an omnidirectional scanner, rays spread evenly over the whole\n"
           "# sphere, rotated randomly about z each scan so that coverage fills in.\n";
  if (section == "safety")
    return "# The safety module: the paper's monitor (C_stop = w1 |r| - w2 |v| + w3 acos(proj), stop\n"
           "# when C_stop < beta), the escape search, the stop planner, the hand-back rule and the\n"
           "# limiter baseline. SI units; beta and the angle term in radians (the paper's units).\n"
           "# Derived from the vehicle (not set here): vehicle_radius, max_thrust_accel,\n"
           "# min_thrust_accel, max_tilt, gravity (`skystop params` says how).\n";
  return "# The built-in human-like operator model (`--pilot operator`): goal-seeking, aggressive,\n"
         "# notices obstacles late and dodges them imperfectly, reacts after a delay, noisy sticks,\n"
         "# per-seed variation. Calibrated so that with no safety help it fails most trials in both\n"
         "# arenas (the paper's operators: 20 % success unassisted); see docs/design.md.\n"
         "type: operator\n";
}

}  // namespace

std::string SectionYaml(const std::string& section) {
  std::ostringstream os;
  os << "# Written by `skystop params --write`; every key is optional, these are the defaults.\n"
     << SectionHeader(section);
  std::string group;
  for (const ParamDecl& d : ParamTable()) {
    if (d.section != section || !d.derived.empty()) continue;
    const size_t dot = d.key.find('.');
    if (!d.heading.empty()) os << "\n# --- " << d.heading << " ---\n";
    std::string key = d.key, indent;
    if (dot != std::string::npos) {
      const std::string g = d.key.substr(0, dot);
      if (g != group) os << g << ":\n";
      group = g;
      key = d.key.substr(dot + 1);
      indent = "  ";
    } else {
      group.clear();
    }
    std::string line = indent + key + ": " + ParamDefaultText(d);
    line.resize(std::max<size_t>(line.size() + 1, 30), ' ');
    os << line << "# " << (d.unit.empty() ? "" : d.unit + ": ") << d.meaning << "\n";
  }
  return os.str();
}

std::string ParamReferenceMarkdown() {
  std::ostringstream os;
  os << "| parameter | unit | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const ParamDecl& d : ParamTable()) {
    std::string range;
    if (d.type == ParamType::kBool) range = "true, false";
    else if (d.type == ParamType::kUnsigned) range = ">= 0";
    else range = (d.lo_open ? "(" : "[") + Num(d.lo) + ", " + Num(d.hi) + "]";
    std::string meaning = d.meaning;
    if (!d.derived.empty()) meaning += "; derived: " + d.derived;
    std::string name = d.Name();
    os << "| `" << name << "` | " << d.unit << " | " << ParamDefaultText(d) << " | " << range << " | "
       << meaning << " |\n";
  }
  return os.str();
}

}  // namespace skystop
