// Benchmarks of the safety module's hot paths in a forest-like observed map: one monitor
// evaluation (k = 10 and k = 0), a full stop plan (median / p99 over many approach states),
// the worst case where every candidate is rejected, and one candidate check.
// Self-contained: its own bucketed MapQuery, no engine dependency.
#include "safety/monitor.h"
#include "safety/stop_planner.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

namespace {

using skystop::safety::MapQuery;
using skystop::safety::Occupancy;
using namespace skystop::safety;

// Occupied cell centres bucketed in 0.5 m cubes; every other cell inside the observed box
// is free, outside it unknown. (A stand-in for the engine's OctoMap adapter.)
class ForestMap : public MapQuery {
 public:
  ForestMap(double size, double density, uint64_t seed)
      : lo_(-size / 2), n_(int(size / kCell)) {
    buckets_.resize(n_ * n_ * nz_);
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(lo_, -lo_), rad(0.15, 0.35);
    for (double x = lo_ + 0.05; x < -lo_; x += res_)  // the floor the sensor sees
      for (double y = lo_ + 0.05; y < -lo_; y += res_) Add({x, y, 0.05});
    const int trunks = static_cast<int>(density * size * size);
    for (int t = 0; t < trunks; ++t) {
      const double cx = u(g), cy = u(g), r = rad(g);
      if (std::hypot(cx, cy) < 1.0) continue;  // keep the origin clear
      trunks_.push_back({cx, cy, r});
      const int m = std::max(8, static_cast<int>(2 * M_PI * r / (0.7 * res_)));
      for (int i = 0; i < m; ++i)
        for (double z = 0.15; z < 8.0; z += res_)
          Add(Snap({cx + r * std::cos(2 * M_PI * i / m), cy + r * std::sin(2 * M_PI * i / m), z}));
    }
    for (auto& b : buckets_) {
      std::sort(b.begin(), b.end(), [](const auto& a, const auto& c) {
        return std::tie(a.x(), a.y(), a.z()) < std::tie(c.x(), c.y(), c.z());
      });
      b.erase(std::unique(b.begin(), b.end()), b.end());
    }
  }
  void OccupiedWithin(const Eigen::Vector3d& p, double r,
                      std::vector<Eigen::Vector3d>* out) const override {
    ForEach(p, r, [&](const Eigen::Vector3d& q) {
      if ((q - p).squaredNorm() <= r * r) out->push_back(q);
      return false;
    });
  }
  double Clearance(const Eigen::Vector3d& p, double maxd) const override {
    double best = maxd * maxd;
    ForEach(p, maxd, [&](const Eigen::Vector3d& q) {
      best = std::min(best, (q - p).squaredNorm());
      return false;
    });
    return std::sqrt(best);
  }
  Occupancy OccupancyAt(const Eigen::Vector3d& p) const override {
    if (p.x() < lo_ || p.y() < lo_ || p.x() >= -lo_ || p.y() >= -lo_ || p.z() < 0 || p.z() > 8)
      return Occupancy::kUnknown;
    const Eigen::Vector3d c = Snap(p);
    bool hit = false;
    ForEach(c, 0.01, [&](const Eigen::Vector3d& q) { return hit = (q - c).squaredNorm() < 1e-10; });
    return hit ? Occupancy::kOccupied : Occupancy::kFree;
  }
  double Resolution() const override { return res_; }
  struct Trunk { double x, y, r; };
  std::vector<Trunk> trunks_;

 private:
  Eigen::Vector3d Snap(const Eigen::Vector3d& p) const {
    return ((p / res_).array().floor() + 0.5).matrix() * res_;
  }
  void Add(const Eigen::Vector3d& p) {
    const int i = std::clamp(int(std::floor((p.x() - lo_) / kCell)), 0, n_ - 1);
    const int j = std::clamp(int(std::floor((p.y() - lo_) / kCell)), 0, n_ - 1);
    const int k = std::clamp(int(std::floor(p.z() / kCell)), 0, nz_ - 1);
    buckets_[(k * n_ + j) * n_ + i].push_back(p);
  }
  template <typename F>
  void ForEach(const Eigen::Vector3d& p, double r, F f) const {
    const int i0 = std::max(0, int(std::floor((p.x() - r - lo_) / kCell)));
    const int i1 = std::min(n_ - 1, int(std::floor((p.x() + r - lo_) / kCell)));
    const int j0 = std::max(0, int(std::floor((p.y() - r - lo_) / kCell)));
    const int j1 = std::min(n_ - 1, int(std::floor((p.y() + r - lo_) / kCell)));
    const int k0 = std::max(0, int(std::floor((p.z() - r) / kCell)));
    const int k1 = std::min(nz_ - 1, int(std::floor((p.z() + r) / kCell)));
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          for (const auto& q : buckets_[(k * n_ + j) * n_ + i])
            if (f(q)) return;
  }
  static constexpr double kCell = 0.5;
  double res_ = 0.1;
  double lo_;
  int n_;
  int nz_ = 17;  // 8.5 m
  std::vector<std::vector<Eigen::Vector3d>> buckets_;
};

const ForestMap& Forest() {
  static const ForestMap map(30.0, 0.08, 7);
  return map;
}

VehicleState State(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  VehicleState s;
  s.p_W = p;
  s.v_W = v;
  s.a_W.setZero();
  s.j_W.setZero();
  s.yaw = std::atan2(v.y(), v.x());
  s.yaw_rate = 0.0;
  return s;
}

// States that trigger a stop: 2 m/s towards a trunk from 1.4 - 1.8 m (surface), various
// headings offsets; deterministic.
std::vector<VehicleState> Approaches(int n) {
  const ForestMap& map = Forest();
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> dist(1.4, 1.8), off(-0.2, 0.2), ang(0, 2 * M_PI);
  SafetyParams p;
  Monitor mon(p);
  std::vector<VehicleState> out;
  while (static_cast<int>(out.size()) < n) {
    const auto& t = map.trunks_[g() % map.trunks_.size()];
    if (std::abs(t.x) > 11 || std::abs(t.y) > 11) continue;
    const double a = ang(g);
    const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0);
    const Eigen::Vector3d pos =
        Eigen::Vector3d(t.x, t.y, 1.5) - dir * (t.r + dist(g)) + off(g) * Eigen::Vector3d(-dir.y(), dir.x(), 0);
    if (map.Clearance(pos, 1.0) < 0.5) continue;
    const VehicleState s = State(pos, 2.0 * dir);
    if (mon.Evaluate(s.p_W, s.v_W, map).stop) out.push_back(s);
  }
  return out;
}

void Percentiles(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["max_us"] = us.back();
}

void BM_Monitor(benchmark::State& state) {
  SafetyParams p;
  p.k = static_cast<int>(state.range(0));
  Monitor mon(p);
  const ForestMap& map = Forest();
  const std::vector<VehicleState> states = Approaches(64);
  size_t i = 0;
  int points = 0;
  for (auto _ : state) {
    const VehicleState& s = states[i++ % states.size()];
    const MonitorResult r = mon.Evaluate(s.p_W, s.v_W, map);
    points += r.evaluated;
    benchmark::DoNotOptimize(r.c_stop_min);
  }
  state.counters["points_evaluated"] =
      benchmark::Counter(points, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_Monitor)->Arg(10)->Arg(0)->Unit(benchmark::kMicrosecond);

// The monitor's own cost: the map query replaced by a copy of the pre-gathered points.
class CachedMap : public ForestMap {
 public:
  using ForestMap::ForestMap;
  void OccupiedWithin(const Eigen::Vector3d&, double,
                      std::vector<Eigen::Vector3d>* out) const override {
    out->insert(out->end(), cached.begin(), cached.end());
  }
  std::vector<Eigen::Vector3d> cached;
};

void BM_MonitorEvalOnly(benchmark::State& state) {
  SafetyParams p;
  p.k = static_cast<int>(state.range(0));
  Monitor mon(p);
  const VehicleState s = Approaches(1)[0];
  static CachedMap map(30.0, 0.08, 7);
  map.cached.clear();
  Forest().OccupiedWithin(s.p_W, MonitorRadius(p, s.v_W.norm()), &map.cached);
  for (auto _ : state) {
    const MonitorResult r = mon.Evaluate(s.p_W, s.v_W, map);
    benchmark::DoNotOptimize(r.c_stop_min);
  }
  state.counters["points_in_radius"] = map.cached.size();
}
BENCHMARK(BM_MonitorEvalOnly)->Arg(10)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_StopPlan(benchmark::State& state) {
  SafetyParams p;
  StopPlanner planner(p);
  const ForestMap& map = Forest();
  const std::vector<VehicleState> states = Approaches(200);
  std::vector<double> us;
  size_t i = 0, escapes = 0, tried = 0;
  for (auto _ : state) {
    const VehicleState& s = states[i % states.size()];
    const auto t0 = std::chrono::steady_clock::now();
    StopTrajectory traj;
    escapes += planner.Plan(0.0, s, map, i, &traj);
    const auto t1 = std::chrono::steady_clock::now();
    tried += planner.candidates_tried();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++i;
  }
  Percentiles(state, us);
  state.counters["escape_rate"] = double(escapes) / i;
  state.counters["candidates_tried"] = double(tried) / i;
}
BENCHMARK(BM_StopPlan)->Unit(benchmark::kMicrosecond);

// Every candidate rejected: 4 m/s at a trunk 0.6 m ahead, so the whole sample is tried.
void BM_StopPlanAllRejected(benchmark::State& state) {
  SafetyParams p;
  StopPlanner planner(p);
  const ForestMap& map = Forest();
  const auto& t = map.trunks_[0];
  const VehicleState s = State({t.x - t.r - 0.6, t.y, 1.5}, {4, 0, 0});
  std::vector<double> us;
  size_t fallbacks = 0, tried = 0, n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    StopTrajectory traj;
    fallbacks += !planner.Plan(0.0, s, map, n, &traj);
    const auto t1 = std::chrono::steady_clock::now();
    tried += planner.candidates_tried();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++n;
  }
  Percentiles(state, us);
  state.counters["fallback_rate"] = double(fallbacks) / n;
  state.counters["candidates_tried"] = double(tried) / n;
}
BENCHMARK(BM_StopPlanAllRejected)->Unit(benchmark::kMicrosecond);

// One candidate: duration search + feasibility + collision check against gathered points.
void BM_CandidateCheck(benchmark::State& state) {
  SafetyParams p;
  StopPlanner planner(p);
  const ForestMap& map = Forest();
  const std::vector<VehicleState> states = Approaches(64);
  size_t i = 0, ok = 0;
  // The sampled candidates of one approach, checked against that plan's gathered points.
  std::vector<std::pair<VehicleState, Eigen::Vector3d>> cases;
  StopTrajectory plan;
  planner.Plan(0.0, states[0], map, 1, &plan);
  for (int c : planner.samples()) cases.push_back({states[0], planner.grid()[c]});
  for (auto _ : state) {
    const auto& [s, e] = cases[i++ % cases.size()];
    StopTrajectory traj;
    double peak = 0;
    if (planner.Solve(0.0, s, e, &traj, &peak)) ok += planner.CollisionFree(traj, map, peak);
    benchmark::DoNotOptimize(ok);
  }
  state.counters["collision_free_rate"] = double(ok) / i;
}
BENCHMARK(BM_CandidateCheck)->Unit(benchmark::kMicrosecond);

}  // namespace
