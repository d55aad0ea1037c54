#include "safety/params.h"

#include <cmath>
#include <sstream>

namespace skystop::safety {
namespace {

std::string Bad(const char* name, const char* expected, double got) {
  std::ostringstream os;
  os.precision(17);
  os << "field '" << name << "': expected " << expected << ", got " << got;
  return os.str();
}

// Each helper returns "" or the message; the first non-empty one wins.
std::string Positive(const char* name, double v) {
  return (std::isfinite(v) && v > 0.0) ? "" : Bad(name, "a finite number > 0", v);
}
std::string NonNegative(const char* name, double v) {
  return (std::isfinite(v) && v >= 0.0) ? "" : Bad(name, "a finite number >= 0", v);
}
std::string InRange(const char* name, double v, double lo, double hi) {
  if (std::isfinite(v) && v >= lo && v <= hi) return "";
  std::ostringstream exp;
  exp << "a number in [" << lo << ", " << hi << "]";
  return Bad(name, exp.str().c_str(), v);
}
std::string IntAtLeast(const char* name, int v, int lo) {
  if (v >= lo) return "";
  std::ostringstream exp;
  exp << "an integer >= " << lo;
  return Bad(name, exp.str().c_str(), v);
}

std::string IntInRange(const char* name, int v, int lo, int hi) {
  if (v >= lo && v <= hi) return "";
  std::ostringstream exp;
  exp << "an integer in [" << lo << ", " << hi << "]";
  return Bad(name, exp.str().c_str(), v);
}

}  // namespace

std::string SafetyParams::Check() const {
  const std::string checks[] = {
      Positive("w1", w1),  // divides the query-radius bound
      NonNegative("w2", w2),
      NonNegative("w3", w3),
      NonNegative("beta", beta),
      NonNegative("speed_floor", speed_floor),
      InRange("search_radius", search_radius, 1e-3, 100.0),
      IntInRange("k", k, 0, 1000000),
      NonNegative("always_stop_distance", always_stop_distance),
      InRange("always_stop_min_proj", always_stop_min_proj, -1.0, 1.0),
      InRange("always_stop_min_speed", always_stop_min_speed, 0.0, 100.0),
      Positive("path_decel", path_decel),
      InRange("path_reaction", path_reaction, 0.0, 10.0),
      InRange("path_buffer", path_buffer, 0.0, 10.0),
      InRange("path_buffer_time", path_buffer_time, 0.0, 100.0),
      InRange("grid_behind_min_speed", grid_behind_min_speed, 0.0, 100.0),
      InRange("path_approach", path_approach, 0.0, 1.0),
      InRange("handback_horizon", handback_horizon, 0.0, 60.0),
      InRange("envelope_range", envelope_range, 0.0, 1000.0),
      InRange("grid_spacing", grid_spacing, 0.01, 10.0),  // bounds the grid to ~10^6 points
      Positive("grid_decel", grid_decel),
      NonNegative("grid_margin", grid_margin),
      InRange("grid_extent_max", grid_extent_max, 1e-3, 50.0),
      InRange("grid_z_half_extent", grid_z_half_extent, 0.0, 20.0),
      NonNegative("escape_q_weight", escape_q_weight),
      NonNegative("escape_d_weight", escape_d_weight),
      NonNegative("escape_d_reference", escape_d_reference),
      NonNegative("escape_f_weight", escape_f_weight),
      InRange("escape_f_reference", escape_f_reference, 0.0, 20.0),
      IntInRange("stratum_samples[0]", stratum_samples[0], 0, 100000),
      IntInRange("stratum_samples[1]", stratum_samples[1], 0, 100000),
      IntInRange("stratum_samples[2]", stratum_samples[2], 0, 100000),
      IntInRange("stratum_samples[3]", stratum_samples[3], 0, 100000),
      IntAtLeast("stratum_samples (sum)",
                 stratum_samples[0] + stratum_samples[1] + stratum_samples[2] +
                     stratum_samples[3], 1),
      NonNegative("stratum_fractions[0]", stratum_fractions[0]),
      NonNegative("stratum_fractions[1]", stratum_fractions[1]),
      NonNegative("stratum_fractions[2]", stratum_fractions[2]),
      NonNegative("stratum_fractions[3]", stratum_fractions[3]),
      InRange("stratum_fractions (sum)",
              stratum_fractions[0] + stratum_fractions[1] + stratum_fractions[2] +
                  stratum_fractions[3], 1.0 - 1e-6, 1.0 + 1e-6),
      Positive("a_max", a_max),
      NonNegative("j_max", j_max),
      Positive("max_thrust_accel", max_thrust_accel),
      NonNegative("gravity", gravity),
      InRange("min_thrust_accel", min_thrust_accel, 0.0, max_thrust_accel),
      InRange("max_tilt", max_tilt, 0.01, 1.5707963267948966),
      NonNegative("vehicle_radius", vehicle_radius),
      NonNegative("collision_margin", collision_margin),
      InRange("check_spacing", check_spacing, 1e-3, 10.0),
      IntInRange("feasibility_samples", feasibility_samples, 2, 100000),
      Positive("duration_nominal_factor", duration_nominal_factor),
      InRange("duration_ratio", duration_ratio, 1.0, 100.0),
      IntInRange("duration_steps", duration_steps, 1, 1000),
      IntInRange("duration_refine", duration_refine, 0, 30),
      Positive("duration_min", duration_min),
      InRange("duration_max", duration_max, duration_min, 1e6),
      Positive("fallback_duration_min", fallback_duration_min),
      InRange("fallback_duration_max", fallback_duration_max, fallback_duration_min, 1e6),
      IntInRange("fallback_steps", fallback_steps, 1, 1000),
      NonNegative("neutral_threshold", neutral_threshold),
      Positive("limiter_max_accel", limiter_max_accel),
      Positive("limiter_max_jerk", limiter_max_jerk),
      NonNegative("limiter_delay", limiter_delay),
      NonNegative("limiter_extra_distance", limiter_extra_distance),
      InRange("limiter_range", limiter_range, 1e-3, 100.0),
      IntInRange("limiter_azimuth_bins", limiter_azimuth_bins, 4, 3600),
      NonNegative("limiter_slab_half_height", limiter_slab_half_height),
      NonNegative("limiter_column_radius", limiter_column_radius),
  };
  for (const std::string& c : checks) {
    if (!c.empty()) return c;
  }
  return "";
}

}  // namespace skystop::safety
