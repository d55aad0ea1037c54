#pragma once
// Constant parameters of the safety module. Defaults are the paper's published values
// (w1, w2, w3, beta, a_max, the strata) and the authors' prototype (search radius,
// always-stop distance, speed floor, grid spacing, escape cost weights); the rest are ours
// and documented per field. Units are SI, angles in radians.

#include <array>
#include <cstdint>

namespace skystop::safety {

/// Every tunable of the monitor, the stop planner, the hand-back rule and the limiter.
struct SafetyParams {
  // ---- Monitor: C_stop = w1 |r| - w2 |v| + w3 acos(proj), stop if C_stop < beta ----
  double w1 = 0.6;    ///< weight of the distance |r| to the obstacle point (1/m)
  double w2 = 0.4;    ///< weight of the speed |v| (s/m)
  double w3 = 1.2;    ///< weight of the angle acos(proj) (1/rad)
  double beta = 0.3;  ///< stop threshold (the paper's units: radians-equivalent cost)
  /// m/s; below it C_stop and the always-stop rule say nothing (the paper: no stop at a near
  /// standstill); the swept-path trigger runs at every speed above zero.
  double speed_floor = 0.01;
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
  double always_stop_min_proj = 0.5;
  /// m/s; the always-stop rule needs at least this speed. Slow flight near obstacles is
  /// left to C_stop (the paper: "the vehicle does not stop when it is near obstacles at low
  /// velocity"); without it, a vehicle holding next to a wall drifts at a few mm/s and the
  /// rule fires on the drift's direction, stop after stop.
  double always_stop_min_speed = 0.3;
  /// When true the always-stop rule only counts points on the vehicle's swept path: within
  /// vehicle_radius + collision_margin of the velocity line. A vehicle hovering 0.3 m above a
  /// pallet otherwise sees surface points within 0.5 m in every horizontal direction and can
  /// never be handed back (seen: a warehouse trial held for 90 s).
  bool always_stop_on_path_only = true;

  // ---- Swept-path trigger (ours, beside C_stop; see monitor.h) ----
  /// Stop when the vehicle's hull, swept straight along the velocity for the stopping
  /// distance, would come within vehicle_radius + collision_margin of an observed point it
  /// is approaching. No speed floor but speed_floor. Closes the slow grazes that C_stop's
  /// angle term lets through (at 0.2 m/s a point 20 deg off the velocity at 0.5 m scores
  /// C_stop 0.64 > beta while the hull clips it).
  bool path_trigger = true;
  /// m/s^2; the deceleration the stopping distance assumes: half of a_max, since a smooth
  /// degree-7 stop needs about twice the constant-deceleration distance.
  double path_decel = 5.0;
  double path_reaction = 0.1;  ///< s; distance lost before a stop bites = this x speed
  /// m added to the stopping distance, or path_buffer_time x speed when that is less: a
  /// hovering vehicle's drift of a centimetre per second sweeps a centimetre, not 0.1 m
  /// (with the full buffer, drift right after a hand-back near a wall re-stopped at once).
  double path_buffer = 0.1;
  double path_buffer_time = 1.0;  ///< s (see path_buffer)
  /// m; a point counts only when the swept path passes it at least this much closer than
  /// it is now (moving along or away from a wall one is already near is no approach).
  double path_approach = 0.02;
  /// A sweep shorter than path_approach / path_approach_ratio counts a point when it closes
  /// on it by this fraction of its own length instead (0.25: a point within 75 degrees of
  /// the motion, in the limit of a short sweep): a creep of millimetres a second sweeps
  /// millimetres, and an absolute 2 cm would never be met (a creep into a wall went unchecked).
  double path_approach_ratio = 0.25;
  /// s; the hand-back also sweeps this much of the commanded motion beyond its stopping
  /// distance, so that control is not returned only to be taken again at once.
  double handback_horizon = 0.5;
  /// Judge a hand-back command at the speed the stop interrupted when that is more than the
  /// command's (supervisor.cpp): the pilot flies on as before once it has control.
  bool handback_resume_speed = true;
  /// m; the speed envelope: in free flight the pilot's commanded speed is capped so that
  /// its stopping distance plus vehicle_radius + collision_margin fits within this range
  /// (the range the map carves free, where escape points and stop paths can be certified).
  /// 0: no envelope.
  double envelope_range = 5.0;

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
  /// m/s; below this speed no point is discarded for being behind: a slow vehicle's
  /// direction says little, and reversing from 0.3 m/s costs nothing.
  double grid_behind_min_speed = 0.5;
  // C_escape = escape_q_weight q - escape_d_weight min(d, escape_d_reference)
  double escape_q_weight = 0.7;    ///< weight of q, the distance to the velocity line
  double escape_d_weight = 0.3;    ///< weight of the clearance d (lowers the cost)
  double escape_d_reference = 1.0; ///< m; clearance beyond this earns nothing more
  /// Weight of the free run f ahead of the point (ours: where the stop leaves the operator;
  /// lowers the cost): - escape_f_weight min(f, escape_f_reference). 0 = the paper's cost.
  double escape_f_weight = 0.0;
  double escape_f_reference = 1.5;  ///< m; a free run beyond this earns nothing more

  // ---- Stratified sampling on cost rank ----
  std::array<int, 4> stratum_samples = {10, 40, 30, 20};  ///< quota per stratum
  /// Fraction of the ranked list in each stratum (best first); must sum to 1.
  std::array<double, 4> stratum_fractions = {0.01, 0.09, 0.40, 0.50};

  // ---- Stop trajectory: feasibility and collision checks ----
  double a_max = 10.0;  ///< m/s^2, bound on |a| over the whole trajectory (the paper's)
  /// m/s^3, bound on |jerk| over the whole trajectory (ours; 0 = none). Jerk is how fast the
  /// thrust vector must turn (body rate ~ |j| / |a + g|): a 0.28 s stop from 0.8 m/s asked
  /// 100 m/s^3, the rotors went bang-bang and the vehicle left its plan by 0.15 m.
  double j_max = 80.0;
  /// m/s^2, bound on |a + g e_z| (collective thrust / mass): 2.5 g thrust-to-weight x 0.9.
  double max_thrust_accel = 2.5 * 9.81 * 0.9;
  double gravity = 9.81;           ///< m/s^2
  /// m/s^2, the controller's floor on the vertical thrust component (it floors the
  /// collective at 0.2 g): a plan needing less cannot be flown.
  double min_thrust_accel = 0.2 * 9.81;
  double max_tilt = 55.0 * 3.14159265358979323846 / 180.0;  ///< rad, the controller's tilt limit
  double vehicle_radius = 0.155;   ///< m (the vehicle is 0.31 m across)
  double collision_margin = 0.1;   ///< m added to vehicle_radius for every clearance check
  double check_spacing = 0.05;     ///< m of arc length between collision-check samples
  int feasibility_samples = 100;   ///< uniform time samples for the |a| and thrust checks
  // Duration search: T0 = clamp(duration_nominal_factor |e - x| / |v|); the ladder
  // T0 * duration_ratio^(i - 2), i = 0..duration_steps-1, clamped; shortest feasible wins.
  double duration_nominal_factor = 2.0;
  double duration_ratio = 1.3;
  int duration_steps = 8;
  /// Bisection steps between the first feasible rung and the one below it (or duration_min):
  /// the shortest feasible duration, not the first rung that fits. 0 (default): the rung;
  /// at 5 the falsifier found 5 collisions in 2000 cases (no tracking margin; safety/README.md).
  int duration_refine = 0;
  /// Start the stop polynomials from the estimated jerk (the paper's boundary condition) or
  /// from zero jerk. The engine's jerk is a finite difference of a finite difference: in a
  /// transient (a command step, rotors saturating) it swings by 100 m/s^3 and a stop planned
  /// from it asks for +-8 m/s^2 within 0.1 s, which the attitude loop cannot follow (a
  /// thicket trial: the vehicle oscillated out of its hold into a trunk). Zero jerk starts
  /// the reference smooth from the current acceleration; the controller absorbs the jerk.
  bool plan_from_jerk = false;
  double duration_min = 0.2;  ///< s
  double duration_max = 5.0;  ///< s
  // Fallback (no goal): the straight brake and a geometric ladder of fallback_steps durations over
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
};

}  // namespace skystop::safety
