#pragma once
// The occupied points around one stop plan, gathered ONCE with MapQuery::OccupiedWithin and
// bucketed in a dense uniform grid, so that the hundreds of clearance queries of a plan cost
// a few bucket visits each instead of a map query. Queries whose sphere leaves the gathered
// ball fall back to MapQuery::Clearance, so every answer is exact over cell centres.

#include "safety/map_query.h"

#include <Eigen/Core>

#include <vector>

namespace skystop::safety {

/// Bucketed occupied cell centres within a ball; exact clearance queries.
class LocalObstacles {
 public:
  /// Gathers the occupied points within `radius` of centre_W and buckets them with edge
  /// `cell` (m). Reuses the buffers of an earlier Build.
  void Build(const MapQuery& map, const Eigen::Vector3d& centre_W, double radius,
             double cell);

  /// Distance to the nearest occupied cell centre, or max_distance when none is closer.
  double Clearance(const Eigen::Vector3d& p_W, double max_distance) const;
  /// True when some occupied cell centre lies strictly closer than `radius` to p_W.
  bool AnyWithin(const Eigen::Vector3d& p_W, double radius) const;

  /// Allocates (and touches) the buffers for `points` points and `buckets` buckets, so that
  /// a Build within them allocates nothing (the first plan of a trial paid ~1.5 ms of page
  /// faults otherwise).
  void Reserve(size_t points, size_t buckets);

  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  /// Queries that fell back to the map since the last Build (for tests and benchmarks).
  int fallbacks() const { return fallbacks_; }

 private:
  bool Covered(const Eigen::Vector3d& p_W, double radius) const;
  // Nearest squared distance over the buckets within Chebyshev ring `ring` of cell (i,j,k).
  double RingMin(int i, int j, int k, int ring, const Eigen::Vector3d& p_W) const;

  const MapQuery* map_ = nullptr;
  Eigen::Vector3d centre_W_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  double cell_ = 1.0;
  Eigen::Vector3d origin_W_ = Eigen::Vector3d::Zero();  // corner of bucket (0,0,0)
  int n_ = 0;                                           // buckets per axis
  std::vector<Eigen::Vector3d> points_;                 // as gathered
  std::vector<Eigen::Vector3d> sorted_;                 // grouped by bucket
  std::vector<int> start_;                              // n^3 + 1 offsets into sorted_
  std::vector<int> bucket_of_, cursor_;                 // scratch
  mutable int fallbacks_ = 0;
};

}  // namespace skystop::safety
