#pragma once
// Stop trajectories (paper, section II-C) and the plan that picks one.
//
// TRAJECTORY. Per axis (x, y, z, yaw), independently, the degree-7 polynomial from the
// current position, velocity, acceleration and jerk to the escape point with zero velocity,
// acceleration and jerk (see polynomial.h for why degree 7). Yaw starts from (yaw, yaw_rate,
// 0, 0) and ends at rest at the minimum-acceleration free end (Polynomial::FreeStopEnd).
//
// DURATION (the paper gives none). Nominal T0 = clamp(duration_nominal_factor |e - x| / |v|,
// duration_min, duration_max) (2 D / v is the constant-deceleration time over D); the ladder
// T0 * duration_ratio^(i-2), i = 0 .. duration_steps-1, clamped to [duration_min,
// duration_max], is searched shortest first; the first dynamically feasible rung and the one
// below it (or duration_min) bracket the shortest feasible T, found by duration_refine
// bisection steps (feasibility is monotone in T here: a longer stop needs less acceleration);
// only that one is collision checked.
//
// FEASIBILITY over the WHOLE trajectory (the prototype only checked its first tenth, per
// axis): at feasibility_samples uniform instants including both ends, |a| <= a_max (the norm),
// |a + g e_z| <= max_thrust_accel, and what the controller can fly: the vertical thrust
// component >= min_thrust_accel and the thrust tilt <= max_tilt (ThrustFeasible).
//
// COLLISION against the observed map: samples no more than check_spacing apart in arc length
// (the time step is check_spacing / peak sampled speed); every sample must lie inside the
// bounds shrunk by vehicle_radius + collision_margin, in an observed FREE cell (unknown is not
// safe; samples within vehicle_radius of the start are exempt: the vehicle is there, inside
// the sensor's minimum range), and at least vehicle_radius + collision_margin from every
// occupied cell centre. Occupied points are gathered ONCE per plan (LocalObstacles).
//
// FALLBACK (no goal position): the same degree-7 stop with each axis' end position left free
// and set to its minimum-integrated-acceleration value, over a geometric ladder of
// fallback_steps durations in [fallback_duration_min, fallback_duration_max], then the
// straight brake: the first that is feasible and collision free; when none is, the feasible
// one whose path keeps the largest clearance from the observed points.
//
// CLOSE STARTS: a stop issued near vehicle_radius + collision_margin of an observed point
// (the swept-path trigger fires there at low speed) checks its samples against
// min(inset, start clearance - path_approach - |v|^2 / a_max) instead: clearance may not
// decrease but for the unavoidable travel of the stop itself (required_clearance()).
//
// BRAKE (the kBrake baseline, and the fallback's last candidate): straight-line constant
// deceleration along -v/|v| at a_max (lowered to what ThrustFeasible allows) until rest; as
// the baseline no escape points and no map check.

#include "safety/escape.h"
#include "safety/local_obstacles.h"
#include "safety/map_query.h"
#include "safety/params.h"
#include "safety/polynomial.h"
#include "safety/types.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace skystop::safety {

/// A stop: per-axis polynomials in tau = t - t0; after their duration the end state is held.
struct StopTrajectory {
  double t0 = kNaN;
  double duration = 0.0;      ///< of x, y, z (s)
  double yaw_duration = 0.0;  ///< of yaw (s)
  std::array<Polynomial, 3> axis;
  Polynomial yaw;

  /// The reference at sim time t (clamped to [t0, t0 + duration]; at rest after the end).
  TrackingReference At(double t) const;
  Eigen::Vector3d Position(double tau) const;
  Eigen::Vector3d Derivative(double tau, int order) const;
  Eigen::Vector3d EndPosition() const { return Position(duration); }
  double EndYaw() const { return yaw.Eval(yaw_duration); }
  double EndTime() const { return t0 + std::max(duration, yaw_duration); }
};

/// Candidate verdicts (Diagnostics::sampled_verdict).
enum Verdict : int { kUntried = 0, kAccepted = 1, kInfeasible = 2, kCollides = 3 };

/// True when the vehicle can fly acceleration a_W: |a| <= a_max, |a + g e_z| <=
/// max_thrust_accel, its vertical part >= min_thrust_accel (the controller's collective
/// floor) and its tilt from vertical <= max_tilt.
bool ThrustFeasible(const SafetyParams& params, const Eigen::Vector3d& a_W);

/// True when ThrustFeasible holds at every sampled instant.
/// *peak_speed (optional) receives the largest sampled speed.
bool Feasible(const SafetyParams& params, const StopTrajectory& traj,
              double* peak_speed = nullptr);

/// Where plans' time went, by phase (wall clock, seconds, summed over the plans made while it
/// is attached with StopPlanner::SetProfile; benchmarks only: a trial attaches none).
struct PlanProfile {
  double gather = 0;     ///< the local obstacle set (LocalObstacles::Build, the start's clearance)
  double grid = 0;       ///< the escape grid and its map queries, costed (BuildEscapeGrid)
  double sampling = 0;   ///< stratified sampling on cost rank
  double solve = 0;      ///< candidates' duration search and feasibility (Solve)
  double collision = 0;  ///< candidates' collision checks against the map (CollisionFree)
  double fallback = 0;   ///< the goal-free fallback, when no candidate passed
  int plans = 0, candidates = 0, fallbacks = 0;
  long points = 0;  ///< occupied points gathered into the local obstacle sets
  double Total() const { return gather + grid + sampling + solve + collision + fallback; }
};

/// Plans stops. Owns its scratch buffers (reused plan to plan).
class StopPlanner {
 public:
  /// Reserves the scratch buffers for the largest grid the parameters allow and a gathered
  /// obstacle set of typical size (see Reserve()).
  explicit StopPlanner(const SafetyParams& params);

  void SetBounds(const Bounds& bounds) { bounds_ = bounds; }
  const Bounds& bounds() const { return bounds_; }
  /// Times each phase of every Plan() into *profile (nullptr: none, the default). A copy of
  /// the planner writes to the same profile.
  void SetProfile(PlanProfile* profile) { profile_ = profile; }

  /// The paper's plan: escape grid, stratified candidates, first safe and feasible one.
  /// Returns true for an escape, false when it fell back (out holds the fallback then).
  bool Plan(double t0, const VehicleState& state, const MapQuery& map, uint64_t seed,
            StopTrajectory* out);
  /// The goal-free fallback stop; gathers the obstacles first unless `gather` is false
  /// (Plan() passes false: it has just gathered them).
  StopTrajectory Fallback(double t0, const VehicleState& state, const MapQuery& map,
                          bool gather = true);
  /// The kBrake baseline's straight-line maximum-deceleration stop.
  StopTrajectory Brake(double t0, const VehicleState& state) const;

  /// The degree-7 stop to e_W with the shortest feasible ladder duration; false if none.
  bool Solve(double t0, const VehicleState& state, const Eigen::Vector3d& e_W,
             StopTrajectory* out, double* peak_speed) const;
  /// The collision check described above, against the obstacles gathered by the last
  /// Plan()/Fallback()/Gather().
  bool CollisionFree(const StopTrajectory& traj, const MapQuery& map,
                     double peak_speed) const;
  /// Gathers the occupied points around state for one plan.
  void Gather(const VehicleState& state, const MapQuery& map);
  /// Smallest clearance from the gathered points along the trajectory (capped at the inset).
  double PathClearance(const StopTrajectory& traj, double peak_speed) const;
  /// The clearance every collision-check sample must keep: vehicle_radius +
  /// collision_margin, or, from a start already closer, a little less than the start's.
  double required_clearance() const { return required_clearance_; }

  // Results of the last Plan():
  int candidates_tried() const { return tried_; }
  const std::vector<Eigen::Vector3d>& grid() const { return grid_; }
  const std::vector<double>& grid_cost() const { return cost_; }
  const std::vector<int>& samples() const { return samples_; }  ///< grid indices, cost order
  const std::vector<int>& verdicts() const { return verdicts_; }
  const LocalObstacles& obstacles() const { return obstacles_; }

 private:
  SafetyParams params_;
  Bounds bounds_;
  LocalObstacles obstacles_;
  std::vector<Eigen::Vector3d> grid_;
  std::vector<double> cost_;
  std::vector<int> samples_, verdicts_;
  int tried_ = 0;
  double required_clearance_ = 0.0;
  PlanProfile* profile_ = nullptr;
};

}  // namespace skystop::safety
