#include "safety/escape.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace skystop::safety {

double GridHalfExtent(const SafetyParams& params, double speed) {
  return std::min(params.grid_extent_max,
                  speed * speed / (2.0 * params.grid_decel) + params.grid_margin);
}

double EscapeCost(const SafetyParams& params, double q, double d, double f) {
  return params.escape_q_weight * q -
         params.escape_d_weight * std::min(d, params.escape_d_reference) -
         params.escape_f_weight * std::min(f, params.escape_f_reference);
}

double FreeRun(const SafetyParams& params, const LocalObstacles& obstacles,
               const Eigen::Vector3d& e_W, const Eigen::Vector3d& u_W) {
  const double tube = params.vehicle_radius + params.collision_margin;
  const double step = std::max(params.grid_spacing, 0.05);
  double s = 0.0;
  while (s < params.escape_f_reference) {
    const double next = std::min(s + step, params.escape_f_reference);
    if (obstacles.AnyWithin(e_W + next * u_W, tube)) return s;
    s = next;
  }
  return params.escape_f_reference;
}

void BuildEscapeGrid(const SafetyParams& params, const Eigen::Vector3d& p_W,
                     const Eigen::Vector3d& v_W, const MapQuery& map,
                     const LocalObstacles& obstacles, const Bounds& bounds,
                     std::vector<Eigen::Vector3d>* points_W, std::vector<double>* costs) {
  points_W->clear();
  costs->clear();
  const double speed = v_W.norm();
  const Eigen::Vector3d u = v_W / speed;
  const double h = params.grid_spacing;
  const double L = GridHalfExtent(params, speed);
  const double inset = params.vehicle_radius + params.collision_margin;
  const int nxy = static_cast<int>(std::floor(L / h));
  const bool discard_behind = params.grid_discard_behind && speed >= params.grid_behind_min_speed;
  const int nz = static_cast<int>(std::floor(params.grid_z_half_extent / h));
  // The free run is horizontal (where the operator flies on); none when v is vertical.
  Eigen::Vector3d u_h(u.x(), u.y(), 0.0);
  const bool free_run = params.escape_f_weight > 0.0 && u_h.norm() > 1e-6;
  if (free_run) u_h.normalize();
  // Snap the grid to multiples of the spacing.
  const Eigen::Vector3d base = (p_W / h).array().round().matrix() * h;
  for (int k = -nz; k <= nz; ++k) {
    for (int j = -nxy; j <= nxy; ++j) {
      for (int i = -nxy; i <= nxy; ++i) {
        const Eigen::Vector3d e = base + h * Eigen::Vector3d(i, j, k);
        const Eigen::Vector3d r = e - p_W;
        const double along = r.dot(u);
        if (discard_behind && along < 0.0) continue;
        if (!bounds.Contains(e, inset)) continue;
        if (map.OccupancyAt(e) != Occupancy::kFree) continue;
        const double cap = std::max(params.escape_d_reference, inset);
        const double d = obstacles.Clearance(e, cap);
        if (d < inset) continue;
        const double q = (r - along * u).norm();
        const double f = free_run ? FreeRun(params, obstacles, e, u_h) : 0.0;
        points_W->push_back(e);
        costs->push_back(EscapeCost(params, q, d, f));
      }
    }
  }
}

void StratifiedSample(const SafetyParams& params, const std::vector<double>& costs,
                      uint64_t seed, std::vector<int>* out) {
  out->clear();
  const int n = static_cast<int>(costs.size());
  if (n == 0) return;
  std::vector<int> rank(n);
  std::iota(rank.begin(), rank.end(), 0);
  auto by_cost = [&](int a, int b) {
    return costs[a] < costs[b] || (costs[a] == costs[b] && a < b);
  };
  std::sort(rank.begin(), rank.end(), by_cost);

  const double total = std::accumulate(params.stratum_fractions.begin(),
                                       params.stratum_fractions.end(), 0.0);
  SplitMixRng rng(seed);
  double cumulative = 0.0;
  int begin = 0;
  for (int s = 0; s < 4; ++s) {
    cumulative += params.stratum_fractions[s];
    const int end = (s == 3) ? n
                             : std::min(n, static_cast<int>(std::ceil(
                                               n * (cumulative / total) - 1e-9)));
    const int size = std::max(0, end - begin);
    const int quota = std::min(size, params.stratum_samples[s]);
    // Partial Fisher-Yates over rank[begin, end).
    for (int m = 0; m < quota; ++m) {
      const int pick = begin + m + static_cast<int>(rng.Below(static_cast<uint64_t>(size - m)));
      std::swap(rank[begin + m], rank[pick]);
      out->push_back(rank[begin + m]);
    }
    begin = std::max(begin, end);
  }
  std::sort(out->begin(), out->end(), by_cost);
}

}  // namespace skystop::safety
