#pragma once
// The imminent-collision monitor (paper, section II-A).
//
// For observed occupied points p with r = p - x and proj = <v/|v|, r/|r|>, points with
// proj < 0 are discarded and C_stop = w1 |r| - w2 |v| + w3 acos(proj). A stop is due when
// any C_stop < beta, or when a point ahead (proj >= always_stop_min_proj) is closer than
// always_stop_distance. Below speed_floor these two rules say nothing (the paper's floor);
// the swept-path trigger below runs at every speed above zero.
//
// WHICH POINTS (our reading of "a set of closest obstacle locations"). The k nearest points
// in plain distance are the wrong set: the sensor sees the floor, the floor is in the map,
// and at 1.5 m altitude the floor voxels right under the vehicle fill a k = 10 set and hide a
// trunk 1.6 m dead ahead. Instead we use the exact bound: acos >= 0, so a point can trigger
// only if w1 |r| < beta + w2 |v|. The monitor queries OccupiedWithin(x, R) with
//   R = min(search_radius, max((beta + w2 |v|) / w1, always_stop_distance)) + 1 mm,
// keeps the points ahead and evaluates all of them (k = 0, default) or the k nearest of them
// (k > 0). With k = 0 the verdict is exactly "any observed point has C_stop < beta".
// c_stop_min is the minimum over that set: NaN when no point lies ahead within R (then every
// point has C_stop >= beta). acos is skipped for points whose lower bound (acos(x) >=
// (pi/2)(1 - x) on [0, 1]) cannot beat the running minimum, which keeps the minimum exact.
//
// The triggering point reported is the one with the minimum C_stop when C_stop < beta;
// when only the always-stop rule fired, the nearest point ahead within always_stop_distance.
//
// SWEPT-PATH TRIGGER (ours, `path_trigger`; safety/README.md). C_stop weighs distance, speed
// and angle; it does not know the hull. At 0.2 m/s a pole point 20 deg off the velocity at
// 0.5 m scores C_stop = 0.3 - 0.08 + 0.42 = 0.64 > beta, yet the hull clips the pole. So,
// beside C_stop: sweep the hull straight along u = v/|v| for the stopping distance
//   H(v) = path_reaction |v| + |v|^2 / (2 path_decel) + min(path_buffer, path_buffer_time |v|)
// and stop when some observed point p with along = u.(p - x) > 0 comes within
// R = vehicle_radius + collision_margin of the swept segment [x, x + H u] (its closest
// approach d_c < R) AND the sweep passes it closer than it is now by
//   |p - x| - d_c > min(path_approach, path_approach_ratio s),  s = min(along, H).
// The second condition is what "approaching" means: flying directly away from, or along, a
// wall one is already near is not a collision course, so a vehicle stopped close to a wall
// can leave it. Its absolute part (2 cm) ignores grazes at flying speeds; its relative part
// keeps a short sweep able to qualify (at 0.01 m/s H is 1.1 cm: an absolute 2 cm was never
// met and a creep flew into the wall). No speed floor; the query radius covers H + R at every
// speed (the search radius does not cap it: at 6 m/s H is 4.3 m).

#include "safety/map_query.h"
#include "safety/params.h"
#include "safety/types.h"

#include <Eigen/Core>

#include <vector>

namespace skystop::safety {

/// One monitor verdict.
struct MonitorResult {
  bool stop = false;          ///< a stop is due
  bool always_stop = false;   ///< the always-stop distance rule fired
  bool path_stop = false;     ///< the swept-path trigger fired
  double c_stop_min = kNaN;   ///< min C_stop over the evaluated points (NaN: none ahead)
  int evaluated = 0;          ///< points ahead that were evaluated
  double min_distance = kNaN; ///< |r| of the point with c_stop_min (m)
  double min_angle = kNaN;    ///< its acos(proj) (rad)
  Eigen::Vector3d min_point_W = Eigen::Vector3d::Constant(kNaN);  ///< that point
  // The triggering point (valid when stop):
  Eigen::Vector3d trigger_W = Eigen::Vector3d::Constant(kNaN);
  double trigger_distance = kNaN;  ///< |r| (m)
  double trigger_angle = kNaN;     ///< acos(proj) (rad)
  double trigger_c_stop = kNaN;    ///< its C_stop
};

/// C_stop of one point, or NaN when it is behind (proj < 0) or |v| or |r| is zero.
double CStop(const SafetyParams& params, const Eigen::Vector3d& r_W,
             const Eigen::Vector3d& v_W);

/// The stopping distance H(v) the swept-path trigger sweeps (m; see the header comment).
double StoppingDistance(const SafetyParams& params, double speed);

/// The query radius the monitor uses at speed `speed` (see the header comment);
/// `extra_horizon` (m) lengthens the swept path (the hand-back's look ahead).
double MonitorRadius(const SafetyParams& params, double speed, double extra_horizon = 0.0);

/// The largest speed whose stopping distance plus vehicle_radius + collision_margin fits in
/// params.envelope_range (infinity when envelope_range is 0).
double EnvelopeSpeed(const SafetyParams& params);

/// Evaluates the monitor; reuses its point buffers (no allocation once warm).
class Monitor {
 public:
  explicit Monitor(const SafetyParams& params) : params_(params) {}

  /// Monitor verdict at position p_W moving with v_W. When evaluated_W is non-null it
  /// receives the points ahead that were evaluated. `extra_horizon` (m) lengthens the
  /// swept path beyond the stopping distance (0 for the monitor itself).
  MonitorResult Evaluate(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                         const MapQuery& map,
                         std::vector<Eigen::Vector3d>* evaluated_W = nullptr,
                         double extra_horizon = 0.0);

 private:
  SafetyParams params_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::pair<double, int>> ahead_;  // (|r|^2, index) of points ahead
};

}  // namespace skystop::safety
