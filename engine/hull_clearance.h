#pragma once
// The true clearance of the vehicle's collision hull: the distance from the hull exactly as
// the physics simulates it (the central body box and the four rotor discs of the X layout,
// at the vehicle's position and attitude, engine/collision_shapes.h) to the true obstacles
// and to the ground. Obstacles are measured with Bullet's GJK closest-point query (EPA for
// the depth of an overlap), each hull part against each obstacle that can be the nearest;
// the ground from the hull's lowest point. Ground truth, like World: for metrics only.

#include "engine/vehicle.h"
#include "engine/world.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <memory>

namespace skystop {

/// Hull-to-world distances for one world and one vehicle (constant once built; queries are
/// const but not thread-safe: one object per thread).
class HullClearance {
 public:
  HullClearance(const World& world, const VehicleParams& params);
  ~HullClearance();
  HullClearance(const HullClearance&) = delete;
  HullClearance& operator=(const HullClearance&) = delete;

  /// Least distance (m) from the hull at (p_W, q_WB) to any obstacle, the ground excluded;
  /// negative when they overlap (minus the deepest penetration); +inf with no obstacles.
  /// The result is exact when it is below `cutoff`; otherwise it is a lower bound that is at
  /// least `cutoff` (a running minimum passes its value and skips the far steps cheaply).
  /// *which receives the nearest obstacle's index when the result is exact (else -1).
  double ToObstacles(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB,
                     double cutoff = std::numeric_limits<double>::infinity(), int* which = nullptr) const;
  /// Height (m) of the hull's lowest point above the ground plane z = 0.
  double ToGround(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB) const;
  /// Radius (m) of the smallest sphere about the centre of mass that holds the hull.
  double BoundingRadius() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop
