#pragma once
// The kLimiter baseline: continuous velocity limiting in the style of PX4 Collision
// Prevention (CollisionPrevention.cpp). It never stops; it limits the pilot's velocity
// command component towards each observed obstacle so that a jerk-limited stop would end
// before the safety distance vehicle_radius + collision_margin + limiter_extra_distance.
//
// BINS (horizontal + vertical, documented reading of "do it in 3D"): PX4 bins obstacles in
// 72 horizontal 5-degree sectors from a horizontal sensor. Our map also holds the floor,
// which a 3D cone binning would treat as a tilted wall ahead and so cap forward speed over
// open ground. So: a point with |dz| <= limiter_slab_half_height and horizontal distance
// > limiter_column_radius goes into one of limiter_azimuth_bins horizontal sectors (distance
// = horizontal distance, direction = the nearest point's horizontal direction); a point with
// horizontal distance <= limiter_column_radius goes into the "up" or "down" bin (distance
// |dz|); other points are ignored. Each bin keeps its nearest point.
//
// LIMIT per bin (PX4's computeMaxSpeedFromDistance with final speed 0):
//   d_eff = d - safety_distance - limiter_delay * max(0, v . u)   (v: current velocity)
//   v_allow = 0.5 (-b + sqrt(b^2 + 8 A d_eff)), b = 4 A^2 / J   (0 when d_eff <= 0)
// and the command's component along u is clipped: if v_cmd . u > v_allow, v_cmd -= (v_cmd .
// u - v_allow) u. Motion away from an obstacle is never limited. Three passes over the bins
// settle the interaction of neighbouring constraints.

#include "safety/map_query.h"
#include "safety/params.h"
#include "safety/types.h"

#include <Eigen/Core>

#include <vector>

namespace skystop::safety {

/// The largest speed from which a stop with accel A and jerk J ends within `distance`.
double MaxSpeedFromDistance(double accel, double jerk, double distance);

/// PX4-style velocity limiter; reuses its buffers.
class VelocityLimiter {
 public:
  explicit VelocityLimiter(const SafetyParams& params);

  /// The limited command for a vehicle at p_W moving with v_W.
  VelocityCommand Limit(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                        const VelocityCommand& pilot, const MapQuery& map);

 private:
  SafetyParams params_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> bin_dist_;           // per bin: nearest distance (inf: empty)
  std::vector<Eigen::Vector3d> bin_dir_;   // per bin: unit direction to that point
};

}  // namespace skystop::safety
