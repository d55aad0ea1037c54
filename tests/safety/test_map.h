#pragma once
// A brute-force MapQuery for tests: occupied cell centres plus free and unknown boxes.
// A point is occupied when an occupied centre shares its cell, else unknown when inside an
// unknown box, else free when inside a free box, else unknown.

#include "safety/map_query.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace skystop::safety::testing {

class TestMap : public MapQuery {
 public:
  explicit TestMap(double resolution = 0.1) : res_(resolution) {}

  /// Snaps p_W to its cell centre and adds it.
  void AddPoint(const Eigen::Vector3d& p_W) { occupied_.push_back(Centre(p_W)); }
  /// Occupied cells filling the axis-aligned box [lo, hi] (surface and inside).
  void AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (double x = lo.x(); x <= hi.x() + 1e-9; x += res_)
      for (double y = lo.y(); y <= hi.y() + 1e-9; y += res_)
        for (double z = lo.z(); z <= hi.z() + 1e-9; z += res_) AddPoint({x, y, z});
  }
  /// A vertical cylinder's surface cells.
  void AddCylinder(double cx, double cy, double radius, double height) {
    const int n = std::max(8, static_cast<int>(2 * M_PI * radius / (0.7 * res_)));
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      for (double z = 0.5 * res_; z <= height; z += res_)
        AddPoint({cx + radius * std::cos(a), cy + radius * std::sin(a), z});
    }
  }
  void AddFree(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) { free_.push_back({lo, hi}); }
  void AddUnknown(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    unknown_.push_back({lo, hi});
  }
  void Dedupe() {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : occupied_) {
      bool dup = false;
      for (const auto& q : out) dup = dup || (p - q).squaredNorm() < 1e-12;
      if (!dup) out.push_back(p);
    }
    occupied_ = out;
  }

  void OccupiedWithin(const Eigen::Vector3d& p_W, double radius,
                      std::vector<Eigen::Vector3d>* out) const override {
    ++queries;
    for (const auto& q : occupied_)
      if ((q - p_W).squaredNorm() <= radius * radius) out->push_back(q);
  }
  double Clearance(const Eigen::Vector3d& p_W, double max_distance) const override {
    double best = max_distance;
    for (const auto& q : occupied_) best = std::min(best, (q - p_W).norm());
    return best;
  }
  Occupancy OccupancyAt(const Eigen::Vector3d& p_W) const override {
    const Eigen::Vector3d c = Centre(p_W);
    for (const auto& q : occupied_)
      if ((q - c).squaredNorm() < 1e-12) return Occupancy::kOccupied;
    for (const auto& [lo, hi] : unknown_)
      if (Inside(p_W, lo, hi)) return Occupancy::kUnknown;
    for (const auto& [lo, hi] : free_)
      if (Inside(p_W, lo, hi)) return Occupancy::kFree;
    return Occupancy::kUnknown;
  }
  double Resolution() const override { return res_; }

  const std::vector<Eigen::Vector3d>& occupied() const { return occupied_; }
  mutable int queries = 0;  ///< OccupiedWithin calls

 private:
  Eigen::Vector3d Centre(const Eigen::Vector3d& p) const {
    return ((p / res_).array().floor() + 0.5).matrix() * res_;
  }
  static bool Inside(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  double res_;
  std::vector<Eigen::Vector3d> occupied_;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> free_, unknown_;
};

}  // namespace skystop::safety::testing
