#include "safety/local_obstacles.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace skystop::safety {

void LocalObstacles::Build(const MapQuery& map, const Eigen::Vector3d& centre_W,
                           double radius, double cell) {
  map_ = &map;
  centre_W_ = centre_W;
  radius_ = radius;
  cell_ = cell;
  fallbacks_ = 0;
  points_.clear();
  map.OccupiedWithin(centre_W, radius, &points_);

  n_ = std::max(1, static_cast<int>(std::ceil(2.0 * radius / cell)));
  origin_W_ = centre_W - Eigen::Vector3d::Constant(0.5 * n_ * cell);
  const int buckets = n_ * n_ * n_;
  start_.assign(buckets + 1, 0);
  bucket_of_.resize(points_.size());
  // Counting sort of the points into buckets.
  for (size_t p = 0; p < points_.size(); ++p) {
    const Eigen::Vector3d q = (points_[p] - origin_W_) / cell;
    const int i = std::clamp(static_cast<int>(std::floor(q.x())), 0, n_ - 1);
    const int j = std::clamp(static_cast<int>(std::floor(q.y())), 0, n_ - 1);
    const int k = std::clamp(static_cast<int>(std::floor(q.z())), 0, n_ - 1);
    bucket_of_[p] = (k * n_ + j) * n_ + i;
    ++start_[bucket_of_[p] + 1];
  }
  for (int b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
  sorted_.resize(points_.size());
  cursor_.assign(start_.begin(), start_.end() - 1);
  for (size_t p = 0; p < points_.size(); ++p) sorted_[cursor_[bucket_of_[p]]++] = points_[p];
}

void LocalObstacles::Reserve(size_t points, size_t buckets) {
  // assign() writes the memory, so its pages are faulted in now; clear() keeps the capacity.
  points_.assign(points, Eigen::Vector3d::Zero());
  sorted_.assign(points, Eigen::Vector3d::Zero());
  bucket_of_.assign(points, 0);
  start_.assign(buckets + 1, 0);
  cursor_.assign(buckets, 0);
  points_.clear();
  sorted_.clear();
  bucket_of_.clear();
  start_.clear();
  cursor_.clear();
}

bool LocalObstacles::Covered(const Eigen::Vector3d& p_W, double radius) const {
  return (p_W - centre_W_).norm() + radius <= radius_;
}

double LocalObstacles::RingMin(int ci, int cj, int ck, int ring,
                               const Eigen::Vector3d& p_W) const {
  double best = std::numeric_limits<double>::infinity();
  auto scan = [&](int row, int i_begin, int i_end) {  // buckets [i_begin, i_end] of a row
    for (int s = start_[row + i_begin]; s < start_[row + i_end + 1]; ++s)
      best = std::min(best, (sorted_[s] - p_W).squaredNorm());
  };
  const int i0 = std::max(0, ci - ring), i1 = std::min(n_ - 1, ci + ring);
  const int j0 = std::max(0, cj - ring), j1 = std::min(n_ - 1, cj + ring);
  const int k0 = std::max(0, ck - ring), k1 = std::min(n_ - 1, ck + ring);
  if (i0 > i1 || j0 > j1 || k0 > k1) return best;
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      const int row = (k * n_ + j) * n_;
      if (std::abs(k - ck) == ring || std::abs(j - cj) == ring) {
        scan(row, i0, i1);  // a face of the shell: the whole row
      } else {              // inside the shell: only its two end buckets
        if (ci - ring >= 0) scan(row, ci - ring, ci - ring);
        if (ring > 0 && ci + ring < n_) scan(row, ci + ring, ci + ring);
      }
    }
  }
  return best;
}

double LocalObstacles::Clearance(const Eigen::Vector3d& p_W, double max_distance) const {
  if (!Covered(p_W, max_distance)) {
    ++fallbacks_;
    return map_->Clearance(p_W, max_distance);
  }
  const Eigen::Vector3d q = (p_W - origin_W_) / cell_;
  const int ci = static_cast<int>(std::floor(q.x()));
  const int cj = static_cast<int>(std::floor(q.y()));
  const int ck = static_cast<int>(std::floor(q.z()));
  const int max_ring = static_cast<int>(std::ceil(max_distance / cell_)) + 1;
  double best2 = max_distance * max_distance;
  for (int ring = 0; ring <= max_ring; ++ring) {
    best2 = std::min(best2, RingMin(ci, cj, ck, ring, p_W));
    // Every point beyond ring `ring` is at least ring * cell away.
    const double reach = ring * cell_;
    if (best2 <= reach * reach) break;
  }
  return std::min(std::sqrt(best2), max_distance);
}

bool LocalObstacles::AnyWithin(const Eigen::Vector3d& p_W, double radius) const {
  if (!Covered(p_W, radius)) {
    ++fallbacks_;
    return map_->Clearance(p_W, radius) < radius;
  }
  const double r2 = radius * radius;
  const Eigen::Vector3d lo = (p_W - origin_W_) / cell_ - Eigen::Vector3d::Constant(radius / cell_);
  const Eigen::Vector3d hi = (p_W - origin_W_) / cell_ + Eigen::Vector3d::Constant(radius / cell_);
  const int i0 = std::max(0, static_cast<int>(std::floor(lo.x())));
  const int j0 = std::max(0, static_cast<int>(std::floor(lo.y())));
  const int k0 = std::max(0, static_cast<int>(std::floor(lo.z())));
  const int i1 = std::min(n_ - 1, static_cast<int>(std::floor(hi.x())));
  const int j1 = std::min(n_ - 1, static_cast<int>(std::floor(hi.y())));
  const int k1 = std::min(n_ - 1, static_cast<int>(std::floor(hi.z())));
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      const int row = (k * n_ + j) * n_;
      for (int s = start_[row + i0]; s < start_[row + i1 + 1]; ++s) {
        if ((sorted_[s] - p_W).squaredNorm() < r2) return true;
      }
    }
  }
  return false;
}

}  // namespace skystop::safety
