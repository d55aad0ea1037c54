#pragma once
// Escape points (paper, section II-B): a uniform grid scaled with speed, costed, and
// downsampled by stratified sampling on cost rank.
//
// GRID. World-axis-aligned, spacing grid_spacing, centred on the vehicle and snapped to the
// spacing so that it does not shimmer with the position. Horizontal half-extent
//   L = min(grid_extent_max, |v|^2 / (2 grid_decel) + grid_margin),
// i.e. the stopping distance at a comfortable deceleration plus a margin, so the grid
// always reaches past where a stop can end; vertical half-extent grid_z_half_extent.
// A point is KEPT only if it is
//   - ahead: (e - x) . v/|v| >= 0 when grid_discard_behind (the paper samples "along the
//     direction of motion"; behind the vehicle q is small too, but reaching it means
//     reversing), at speeds of grid_behind_min_speed or more (slower, every direction),
//   - inside the bounds shrunk by vehicle_radius + collision_margin,
//   - observed FREE (unknown space is not safe),
//   - at clearance d >= vehicle_radius + collision_margin from every occupied cell centre.
// COST. The paper prints C = w1 q + w2 d but says clearance must LOWER the cost; we follow
// the text and the authors' prototype: C_escape = escape_q_weight q - escape_d_weight
// min(d, escape_d_reference). The clamp stops far-away open space from outbidding points
// near the velocity line once the clearance is comfortable.
// WHERE THE STOP LEAVES THE OPERATOR (ours; escape_f_weight 0 is the paper's cost): a point
// straight in front of the obstacle that fired the monitor has q = 0, but from there the way
// on is blocked and the operator must turn away and look for another before flying on. So
// the cost also rewards the free run f ahead of the point, the distance along v/|v| a hull of
// radius vehicle_radius + collision_margin can travel from it before touching an observed
// point (steps of grid_spacing, capped at escape_f_reference):
//   C_escape = escape_q_weight q - escape_d_weight min(d, d_ref) - escape_f_weight min(f, f_ref).
// A point a little to the side of the obstacle, with the line past it clear, now beats the
// one dead in front of it; the trajectory to either is checked the same way.

#include "safety/local_obstacles.h"
#include "safety/map_query.h"
#include "safety/params.h"
#include "safety/random.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace skystop::safety {

/// Axis-aligned bounds for escape points and trajectories (default: unbounded).
struct Bounds {
  Eigen::Vector3d lo_W = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d hi_W = Eigen::Vector3d::Constant(1e300);
  /// True when p_W lies inside the bounds shrunk by `inset` on every side.
  bool Contains(const Eigen::Vector3d& p_W, double inset) const {
    return (p_W.array() >= lo_W.array() + inset).all() &&
           (p_W.array() <= hi_W.array() - inset).all();
  }
};

/// Horizontal half-extent of the escape grid at speed `speed`.
double GridHalfExtent(const SafetyParams& params, double speed);

/// C_escape of a point with line distance q, clearance d and free run ahead f.
double EscapeCost(const SafetyParams& params, double q, double d, double f = 0.0);

/// The free run ahead of e_W along the unit u_W (see the header comment), in [0, f_ref].
double FreeRun(const SafetyParams& params, const LocalObstacles& obstacles,
               const Eigen::Vector3d& e_W, const Eigen::Vector3d& u_W);

/// Builds the filtered, costed escape grid around p_W moving with v_W (|v_W| > 0).
/// `obstacles` must cover the grid's ball (see GridHalfExtent) plus escape_d_reference.
void BuildEscapeGrid(const SafetyParams& params, const Eigen::Vector3d& p_W,
                     const Eigen::Vector3d& v_W, const MapQuery& map,
                     const LocalObstacles& obstacles, const Bounds& bounds,
                     std::vector<Eigen::Vector3d>* points_W, std::vector<double>* costs);

/// Stratified sampling on cost rank. Ranks the costs (ascending, ties by index), splits the
/// ranked list at the cumulative stratum_fractions (boundary b = ceil(n * cumulative), so
/// with n = 1000 the strata are ranks [0,10), [10,100), [100,500), [500,1000)), draws
/// stratum_samples[s] indices uniformly without replacement from stratum s (all of them when
/// it holds fewer), and returns the drawn indices sorted by cost (ties by index).
void StratifiedSample(const SafetyParams& params, const std::vector<double>& costs,
                      uint64_t seed, std::vector<int>* out);

}  // namespace skystop::safety
