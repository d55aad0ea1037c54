// Sensing and mapping benchmarks: one scan of the default sensor in the forest arena, the
// observed map's update (lazy and eager OctoMap), octomap's own insertPointCloud for
// comparison, the map queries the safety module makes, and the scans of whole real trials
// (forest and warehouse, the operator pilot, safety on): every scan of the trial raycast
// again from the flown positions, and all of them integrated into a fresh map.
#include "engine/observed_map.h"
#include "engine/param_table.h"
#include "engine/sensor.h"
#include "engine/trial.h"
#include "engine/world.h"

#include <benchmark/benchmark.h>
#include <map>
#include <memory>
#include <octomap/OcTree.h>
#include <string>
#include <utility>
#include <vector>

namespace {

using skystop::ObservedMap;
using skystop::RangeSensor;
using skystop::Scan;
using skystop::Trial;
using skystop::TrialState;
using skystop::MakeTrialConfig;
namespace safety = skystop::safety;

struct Forest {
  skystop::World world = skystop::LoadWorld("forest", 1);
  skystop::WorldIndex index{world, 1.0};
  skystop::SensorParams sensor = skystop::LoadSensorParams(SKYSTOP_ASSETS_DIR "/sensor.yaml");
};

Forest& TheForest() {
  static Forest f;
  return f;
}

/// The vehicle's position at scan k flying down the forest at 2 m/s, 1.5 m up.
Eigen::Vector3d PathPoint(long k) {
  const double x = -3.0 + 0.2 * static_cast<double>(k % 300);
  return Eigen::Vector3d(x, 0.3 * std::sin(0.05 * k), 1.5);
}

void BM_SensorScan(benchmark::State& st) {
  Forest& f = TheForest();
  RangeSensor sensor(f.sensor, 1);
  Scan scan;
  long k = 0;
  for (auto _ : st) sensor.Take(f.index, PathPoint(k++), &scan);
  st.counters["rays"] = static_cast<double>(scan.returns.size());
}
BENCHMARK(BM_SensorScan)->Unit(benchmark::kMicrosecond);

void MapUpdate(benchmark::State& st, bool eager, double carve) {
  Forest& f = TheForest();
  RangeSensor sensor(f.sensor, 1);
  auto fresh_map = [&] {
    return std::make_unique<ObservedMap>(f.sensor.map_resolution, f.world.bounds_min,
                                         f.world.bounds_max, eager, carve);
  };
  std::unique_ptr<ObservedMap> map = fresh_map();
  std::vector<Scan> scans(400);
  for (long k = 0; k < 400; ++k) sensor.Take(f.index, PathPoint(k), &scans[k]);
  for (int k = 0; k < 20; ++k) map->Insert(scans[k]);  // warm: the first two seconds
  long k = 20, cells = 0, fresh = 0, cubes = 0;
  for (auto _ : st) {
    const skystop::MapUpdateStats s = map->Insert(scans[k]);
    cells += s.cells_visited;
    cubes += s.cubes_visited;
    fresh += s.new_free + s.new_occupied;
    if (++k == 400) {
      st.PauseTiming();
      map = fresh_map();
      for (k = 0; k < 20; ++k) map->Insert(scans[k]);
      st.ResumeTiming();
    }
  }
  st.counters["cells_visited"] = benchmark::Counter(double(cells), benchmark::Counter::kAvgIterations);
  st.counters["cubes_visited"] = benchmark::Counter(double(cubes), benchmark::Counter::kAvgIterations);
  st.counters["new_cells"] = benchmark::Counter(double(fresh), benchmark::Counter::kAvgIterations);
}
void BM_MapUpdate(benchmark::State& st) { MapUpdate(st, false, TheForest().sensor.carve_range); }
void BM_MapUpdateEagerOctree(benchmark::State& st) { MapUpdate(st, true, TheForest().sensor.carve_range); }
BENCHMARK(BM_MapUpdate)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MapUpdateEagerOctree)->Unit(benchmark::kMicrosecond)->Iterations(60);

/// OctoMap's own insertPointCloud on the same scans: the baseline the design works around.
void BM_OctomapInsertPointCloud(benchmark::State& st) {
  Forest& f = TheForest();
  RangeSensor sensor(f.sensor, 1);
  octomap::OcTree tree(f.sensor.map_resolution);
  long k = 0;
  Scan scan;
  for (auto _ : st) {
    st.PauseTiming();
    sensor.Take(f.index, PathPoint(k++), &scan);
    octomap::Pointcloud cloud;
    for (const auto& r : scan.returns)
      if (r.hit) cloud.push_back(r.end_W.x(), r.end_W.y(), r.end_W.z());
    const Eigen::Vector3d o = scan.origin_W;
    st.ResumeTiming();
    tree.insertPointCloud(cloud, octomap::point3d(float(o.x()), float(o.y()), float(o.z())),
                          f.sensor.range);
  }
}
BENCHMARK(BM_OctomapInsertPointCloud)->Unit(benchmark::kMillisecond)->Iterations(10);

struct WarmMap {
  ObservedMap map{0.1, TheForest().world.bounds_min, TheForest().world.bounds_max};
  WarmMap() {
    RangeSensor sensor(TheForest().sensor, 1);
    Scan scan;
    for (long k = 0; k < 60; ++k) {
      sensor.Take(TheForest().index, PathPoint(k), &scan);
      map.Insert(scan);
    }
  }
};

void BM_OccupiedWithin(benchmark::State& st) {
  static WarmMap w;
  std::vector<Eigen::Vector3d> pts;
  const double r = st.range(0) / 100.0;
  for (auto _ : st) {
    pts.clear();
    w.map.OccupiedWithin(PathPoint(59), r, &pts);
    benchmark::DoNotOptimize(pts.data());
  }
  st.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_OccupiedWithin)->Arg(110)->Arg(183)->Arg(300);

void BM_Clearance(benchmark::State& st) {
  static WarmMap w;
  long k = 0;
  for (auto _ : st) {
    const Eigen::Vector3d p = PathPoint(59) + Eigen::Vector3d(0.01 * (k++ % 50), 0, 0);
    benchmark::DoNotOptimize(w.map.Clearance(p, 3.0));
  }
}
BENCHMARK(BM_Clearance);

/// The scans of one whole trial (operator pilot, safety on, the world's time limit): the
/// trial is flown once and, at each of its scans, a second sensor with the trial's seed takes
/// the same scan from the same position, so `scans` is the trial's own stream of scans.
struct TrialScans {
  skystop::TrialConfig cfg;
  std::vector<Eigen::Vector3d> origins;
  std::vector<Scan> scans;
  double sim_s = 0;
};

const TrialScans& RecordedTrial(const std::string& world, uint64_t seed) {
  static std::map<std::pair<std::string, uint64_t>, std::unique_ptr<TrialScans>> cache;
  auto& slot = cache[{world, seed}];
  if (slot) return *slot;
  slot = std::make_unique<TrialScans>();
  TrialScans& r = *slot;
  r.cfg = skystop::MakeTrialConfig(world, "operator", skystop::safety::Method::kOn, seed, 0);
  skystop::Trial trial(r.cfg);
  RangeSensor sensor(r.cfg.sensor, r.cfg.seed);
  const skystop::WorldIndex index(r.cfg.world, 1.0);
  double next_scan = 0;
  while (!trial.Done()) {
    if (trial.t() + 1e-9 >= next_scan) {
      r.origins.push_back(trial.body().p_W);
      r.scans.emplace_back();
      sensor.Take(index, trial.body().p_W, &r.scans.back());
      next_scan += 1.0 / r.cfg.sensor.rate_hz;
    }
    trial.Step();
  }
  r.sim_s = trial.t();
  return r;
}

/// Every scan of a whole trial into a fresh map, one iteration per trial: the figure is the
/// map update per scan averaged over the trial (the first scans, when everything is new,
/// included, as in the trial itself).
void TrialMapUpdate(benchmark::State& st, const std::string& world) {
  const TrialScans& r = RecordedTrial(world, 3);
  const skystop::SensorParams& sp = r.cfg.sensor;
  long cells = 0, cubes = 0, fresh = 0, scans = 0;
  for (auto _ : st) {
    st.PauseTiming();
    auto map = std::make_unique<ObservedMap>(sp.map_resolution, r.cfg.world.bounds_min,
                                             r.cfg.world.bounds_max, sp.eager_octree,
                                             sp.carve_range);
    st.ResumeTiming();
    for (const Scan& scan : r.scans) {
      const skystop::MapUpdateStats s = map->Insert(scan);
      cells += s.cells_visited;
      cubes += s.cubes_visited;
      fresh += s.new_free + s.new_occupied;
    }
    scans += static_cast<long>(r.scans.size());
    st.PauseTiming();
    map.reset();
    st.ResumeTiming();
  }
  const double n = static_cast<double>(std::max(1l, scans));
  st.counters["scans"] = static_cast<double>(r.scans.size());
  // Seconds of map update per scan (Google Benchmark prints it with an SI prefix: 1.2m = 1.2 ms).
  st.counters["s_per_scan"] = benchmark::Counter(n, benchmark::Counter::kIsRate |
                                                        benchmark::Counter::kInvert);
  st.counters["cells_visited"] = cells / n;
  st.counters["cubes_visited"] = cubes / n;
  st.counters["new_cells"] = fresh / n;
}
void BM_TrialMapUpdateForest(benchmark::State& st) { TrialMapUpdate(st, "forest"); }
void BM_TrialMapUpdateWarehouse(benchmark::State& st) { TrialMapUpdate(st, "warehouse"); }
BENCHMARK(BM_TrialMapUpdateForest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrialMapUpdateWarehouse)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// The same trial's raycasts against the true world (RangeSensor::Take from the flown
/// positions), the limit the map update is measured against.
void TrialSensorScans(benchmark::State& st, const std::string& world) {
  const TrialScans& r = RecordedTrial(world, 3);
  const skystop::WorldIndex index(r.cfg.world, 1.0);
  Scan scan;
  long scans = 0;
  for (auto _ : st) {
    RangeSensor sensor(r.cfg.sensor, r.cfg.seed);
    for (const Eigen::Vector3d& o : r.origins) sensor.Take(index, o, &scan);
    scans += static_cast<long>(r.origins.size());
  }
  st.counters["scans"] = static_cast<double>(r.origins.size());
  st.counters["s_per_scan"] = benchmark::Counter(static_cast<double>(std::max(1l, scans)),
                                                 benchmark::Counter::kIsRate |
                                                     benchmark::Counter::kInvert);
}
void BM_TrialSensorScansForest(benchmark::State& st) { TrialSensorScans(st, "forest"); }
void BM_TrialSensorScansWarehouse(benchmark::State& st) { TrialSensorScans(st, "warehouse"); }
BENCHMARK(BM_TrialSensorScansForest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrialSensorScansWarehouse)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// A trial's whole state saved (Trial::Save, what the game's rewind keeps every 0.5 s and
// falsify --branches every 0.2 s) 30 s into a flight: the map's cell blocks are shared
// with the trial (copy on write), its KD-tree cloned; and the same state put back.
Trial* FlownThirtySeconds(const std::string& world) {
  static std::map<std::string, std::unique_ptr<Trial>> trials;
  std::unique_ptr<Trial>& t = trials[world];
  if (!t) {
    t = std::make_unique<Trial>(MakeTrialConfig(world, "operator", safety::Method::kOn, 3, 0));
    while (!t->Done() && t->t() < 30.0) t->Step();
  }
  return t.get();
}
void TrialSave(benchmark::State& st, const std::string& world) {
  const Trial* trial = FlownThirtySeconds(world);
  for (auto _ : st) {
    TrialState s = trial->Save();
    benchmark::DoNotOptimize(s.t);
  }
}
void TrialSaveTo(benchmark::State& st, const std::string& world) {
  const Trial* trial = FlownThirtySeconds(world);
  TrialState s = trial->Save();
  for (auto _ : st) trial->SaveTo(&s);  // the game's ring: into an old checkpoint's buffers
}
void TrialRestore(benchmark::State& st, const std::string& world) {
  Trial* trial = FlownThirtySeconds(world);
  const TrialState s = trial->Save();
  for (auto _ : st) trial->Restore(s);
}
void BM_TrialSaveForest(benchmark::State& st) { TrialSave(st, "forest"); }
void BM_TrialSaveWarehouse(benchmark::State& st) { TrialSave(st, "warehouse"); }
void BM_TrialSaveToForest(benchmark::State& st) { TrialSaveTo(st, "forest"); }
void BM_TrialSaveToWarehouse(benchmark::State& st) { TrialSaveTo(st, "warehouse"); }
BENCHMARK(BM_TrialSaveToForest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrialSaveToWarehouse)->Unit(benchmark::kMicrosecond);
void BM_TrialRestoreForest(benchmark::State& st) { TrialRestore(st, "forest"); }
void BM_TrialRestoreWarehouse(benchmark::State& st) { TrialRestore(st, "warehouse"); }
BENCHMARK(BM_TrialSaveForest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrialSaveWarehouse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrialRestoreForest)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrialRestoreWarehouse)->Unit(benchmark::kMicrosecond);

}  // namespace
