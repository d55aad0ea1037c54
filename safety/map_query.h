#pragma once
// The safety module's only view of the world: the map the sensor has observed.
// Shaped like OMPL's StateValidityChecker: a planner asks about points, never about
// geometry it has not seen. The engine implements it over its observed map
// (engine/observed_map.h).

#include <Eigen/Core>

#include <vector>

namespace skystop::safety {

/// What the observed map knows about one point of space.
enum class Occupancy { kUnknown, kFree, kOccupied };

/// Read-only queries on an observed occupancy map (world frame, metres).
class MapQuery {
 public:
  virtual ~MapQuery() = default;

  /// Appends to *out the centres of occupied cells within `radius` of p_W (unsorted).
  virtual void OccupiedWithin(const Eigen::Vector3d& p_W, double radius,
                              std::vector<Eigen::Vector3d>* out) const = 0;

  /// Distance from p_W to the nearest occupied cell centre, or `max_distance` when none is
  /// closer. Exact over cell centres (not a lower bound on the true surface distance).
  virtual double Clearance(const Eigen::Vector3d& p_W, double max_distance) const = 0;

  /// Occupied, free (observed empty) or unknown (never observed) at p_W.
  virtual Occupancy OccupancyAt(const Eigen::Vector3d& p_W) const = 0;

  /// Edge length of one map cell (m).
  virtual double Resolution() const = 0;
};

}  // namespace skystop::safety
