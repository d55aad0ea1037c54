#pragma once
// Constant parameters of the safety module. Defaults are the paper's published values
// (w1, w2, w3, beta, a_max, the strata) and the authors' prototype (search radius,
// always-stop distance, speed floor, grid spacing, escape cost weights); the rest are ours
// and documented per field. Units are SI, angles in radians.

#include <array>
#include <cstdint>
#include <string>

namespace skystop::safety {

/// Every tunable of the monitor, the stop planner, the hand-back rule and the limiter.
struct SafetyParams {
  // ---- Monitor: C_stop = w1 |r| - w2 |v| + w3 acos(proj), stop if C_stop < beta ----
  double w1 = 0.6;    ///< weight of the distance |r| to the obstacle point (1/m)
  double w2 = 0.4;    ///< weight of the speed |v| (s/m)
  double w3 = 1.2;    ///< weight of the angle acos(proj) (1/rad)
  double beta = 0.3;  ///< stop threshold (the paper's units: radians-equivalent cost)
  double speed_floor = 0.01;  ///< m/s; below it the direction is undefined and nothing stops
  /// m; the largest query radius. The monitor queries min(search_radius, the exact trigger
  /// bound (beta + w2|v|)/w1, but at least always_stop_distance) + 1 mm.
  double search_radius = 3.0;
  /// Maximum number of points evaluated, nearest first; 0 = every point within the radius
  /// (the default: the floor under the vehicle would crowd a small k set, see monitor.h).
  int k = 0;
  /// m; a point ahead (proj >= always_stop_min_proj) closer than this always stops.
  double always_stop_distance = 0.5;
  /// The always-stop rule only looks at points with proj >= this (0: the half-space ahead,
  /// -1: every direction). Points behind are being left and would trap a backing vehicle.
  double always_stop_min_proj = 0.0;
  /// m/s; the always-stop rule needs at least this speed. Slow flight near obstacles is
  /// left to C_stop (the paper: "the vehicle does not stop when it is near obstacles at low
  /// velocity"); without it, a vehicle holding next to a wall drifts at a few mm/s and the
  /// rule fires on the drift's direction, stop after stop.
  double always_stop_min_speed = 0.0;
  /// When true the always-stop rule only counts points on the vehicle's swept path: within
  /// vehicle_radius + collision_margin of the velocity line. A vehicle hovering 0.3 m above a
  /// pallet otherwise sees surface points within 0.5 m in every horizontal direction and can
  /// never be handed back (seen: a warehouse trial held for 90 s).
  bool always_stop_on_path_only = false;

  // ---- Escape grid ----
  double grid_spacing = 0.3;  ///< m between grid points
  /// m/s^2; the nominal deceleration that sizes the grid: its horizontal half-extent is
  /// |v|^2 / (2 grid_decel) + grid_margin, capped at grid_extent_max.
  double grid_decel = 5.0;
  double grid_margin = 1.0;        ///< m added to the nominal stopping distance
  double grid_extent_max = 4.0;    ///< m, cap on the horizontal half-extent
  double grid_z_half_extent = 1.0; ///< m, vertical half-extent around the vehicle
  /// Drop grid points behind the vehicle (along-track coordinate < 0). The paper samples
  /// "along the direction of motion"; behind points have q = 0 on the velocity line too.
  bool grid_discard_behind = true;
  // C_escape = escape_q_weight q - escape_d_weight min(d, escape_d_reference)
  double escape_q_weight = 0.7;    ///< weight of q, the distance to the velocity line
  double escape_d_weight = 0.3;    ///< weight of the clearance d (lowers the cost)
  double escape_d_reference = 1.0; ///< m; clearance beyond this earns nothing more

  // ---- Stratified sampling on cost rank ----
  std::array<int, 4> stratum_samples = {10, 40, 30, 20};  ///< quota per stratum
  /// Fraction of the ranked list in each stratum (best first); must sum to 1.
  std::array<double, 4> stratum_fractions = {0.01, 0.09, 0.40, 0.50};

  // ---- Stop trajectory: feasibility and collision checks ----
  double a_max = 10.0;  ///< m/s^2, bound on |a| over the whole trajectory (the paper's)
  /// m/s^2, bound on |a + g e_z| (collective thrust / mass): 2.5 g thrust-to-weight x 0.9.
  double max_thrust_accel = 2.5 * 9.81 * 0.9;
  double gravity = 9.81;           ///< m/s^2
  double vehicle_radius = 0.155;   ///< m (the vehicle is 0.31 m across)
  double collision_margin = 0.1;   ///< m added to vehicle_radius for every clearance check
  double check_spacing = 0.05;     ///< m of arc length between collision-check samples
  int feasibility_samples = 100;   ///< uniform time samples for the |a| and thrust checks
  // Duration search: T0 = clamp(duration_nominal_factor |e - x| / |v|); the ladder
  // T0 * duration_ratio^(i - 2), i = 0..duration_steps-1, clamped; shortest feasible wins.
  double duration_nominal_factor = 2.0;
  double duration_ratio = 1.3;
  int duration_steps = 8;
  double duration_min = 0.2;  ///< s
  double duration_max = 5.0;  ///< s
  // Fallback (no goal): geometric ladder of fallback_steps durations over
  // [fallback_duration_min, fallback_duration_max]; the shortest feasible one.
  double fallback_duration_min = 0.2;  ///< s
  double fallback_duration_max = 3.0;  ///< s
  int fallback_steps = 12;

  // ---- Hand-back after a stop ----
  double neutral_threshold = 0.1;  ///< m/s; |v_cmd| below this counts as neutral sticks

  // ---- Limiter baseline (PX4 Collision Prevention style) ----
  double limiter_max_accel = 5.0;   ///< m/s^2 of the assumed braking
  double limiter_max_jerk = 20.0;   ///< m/s^3 of the assumed braking
  double limiter_delay = 0.2;       ///< s; distance lost to delay = delay * approach speed
  double limiter_extra_distance = 0.3;  ///< m beyond vehicle_radius + collision_margin
  double limiter_range = 3.0;       ///< m, largest obstacle distance considered
  int limiter_azimuth_bins = 72;    ///< horizontal direction bins (PX4: 72 of 5 deg)
  double limiter_slab_half_height = 0.5;  ///< m; |dz| <= this: a horizontal obstacle
  double limiter_column_radius = 0.3;     ///< m; horizontal distance <= this: above/below

  uint64_t seed = 0;  ///< seeds the stratified sampling (mixed with the stop's index)

  /// "" when every field is valid, else "field 'NAME': expected ..., got ..." for the first
  /// bad field. NaN is rejected everywhere; negatives where meaningless.
  std::string Check() const;
};

}  // namespace skystop::safety
