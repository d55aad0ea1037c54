// `skystop bench`: the headless real-time factor (simulated seconds per wall second) of
// trials on one core, physics and control alone and with sensing, mapping and safety on;
// then the two costs of a scan timed apart (the raycasts against the true world and the map
// update), and how far the whole trial and the map update are from their limits.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/trial.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

namespace skystop::app {
namespace {

struct BenchOptions {
  std::string world = "forest", pilot = "operator";
  int trials = 3;
  uint64_t seed = 1;
};

struct Figure {
  double sim_s = 0, wall_s = 0, map_us = 0;
  long steps = 0;
};

Figure Measure(const BenchOptions& o, safety::Method m, bool sensing) {
  Figure f;
  for (int i = 0; i < o.trials; ++i) {
    TrialConfig cfg = MakeTrialConfig(o.world, o.pilot, m, o.seed + i, 0);
    cfg.sensing = sensing;
    Trial trial(cfg);
    const long t0 = WallMicros();
    trial.RunToEnd();
    f.wall_s += (WallMicros() - t0) * 1e-6;
    f.sim_s += trial.t();
    f.steps += std::lround(trial.t() / trial.dt());
  }
  return f;
}

/// The scans of the safety-on trials, taken again from the flown positions by a second
/// sensor with each trial's seed (the trial's own stream of scans) and integrated into a
/// fresh map: the raycasts (RangeSensor::Take) and the map update (ObservedMap::Insert)
/// timed apart.
struct ScanCost {
  long scans = 0;
  double take_s = 0, insert_s = 0;
};

ScanCost MeasureScans(const BenchOptions& o) {
  ScanCost c;
  for (int i = 0; i < o.trials; ++i) {
    const TrialConfig cfg = MakeTrialConfig(o.world, o.pilot, safety::Method::kOn, o.seed + i, 0);
    Trial trial(cfg);
    RangeSensor sensor(cfg.sensor, cfg.seed);
    const WorldIndex index(cfg.world, 1.0);
    const SensorParams& sp = cfg.sensor;
    ObservedMap map(sp.map_resolution, cfg.world.bounds_min, cfg.world.bounds_max, sp.eager_octree,
                    sp.carve_range);
    Scan scan;
    double next_scan = 0;
    while (!trial.Done()) {
      if (trial.t() + 1e-9 >= next_scan) {  // the trial's own schedule (engine/trial.cpp)
        const long t0 = WallMicros();
        sensor.Take(index, trial.body().p_W, &scan);
        const long t1 = WallMicros();
        map.Insert(scan);
        const long t2 = WallMicros();
        c.take_s += (t1 - t0) * 1e-6;
        c.insert_s += (t2 - t1) * 1e-6;
        ++c.scans;
        next_scan += 1.0 / sp.rate_hz;
      }
      trial.Step();
    }
  }
  return c;
}

int Bench(const BenchOptions& o) {
  try {
    if (o.trials < 1) throw InputError("--trials: expected at least 1");
    std::printf("skystop bench: world %s, pilot %s, %d trial(s) per row, one core\n",
                o.world.c_str(), o.pilot.c_str(), o.trials);
    std::printf("%-44s %10s %10s %12s %14s\n", "configuration", "sim s", "wall s", "real-time x",
                "steps / s");
    struct Row {
      const char* name;
      safety::Method m;
      bool sensing;
    };
    const Row rows[] = {{"physics + control (no sensing, safety off)", safety::Method::kOff, false},
                        {"+ sensing and mapping (safety off)", safety::Method::kOff, true},
                        {"+ safety on (the paper's method)", safety::Method::kOn, true}};
    double rtf[3] = {0, 0, 0};
    int k = 0;
    for (const Row& r : rows) {
      const Figure f = Measure(o, r.m, r.sensing);
      rtf[k++] = f.sim_s / std::max(f.wall_s, 1e-9);
      std::printf("%-44s %10.1f %10.3f %12.1f %14.0f\n", r.name, f.sim_s, f.wall_s,
                  f.sim_s / std::max(f.wall_s, 1e-9), f.steps / std::max(f.wall_s, 1e-9));
    }
    const ScanCost c = MeasureScans(o);
    const double n = static_cast<double>(std::max(1l, c.scans));
    const double take_ms = c.take_s / n * 1e3, insert_ms = c.insert_s / n * 1e3;
    std::printf("\nper scan (the %ld scans of the safety-on trials, taken again and timed apart):\n",
                c.scans);
    std::printf("  %-58s %8.3f ms\n", "raycasts against the true world (RangeSensor::Take)", take_ms);
    std::printf("  %-58s %8.3f ms\n", "map update (ObservedMap::Insert)", insert_ms);
    std::printf("how far each part is from its limit:\n");
    std::printf("  %-58s %8.1fx   (limit 1x)\n", "whole trial with safety on / physics + control alone",
                rtf[0] / std::max(rtf[2], 1e-9));
    std::printf("  %-58s %8.1fx   (limit 1x)\n", "map update / the raycasts it integrates, per scan",
                insert_ms / std::max(take_ms, 1e-9));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop bench: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterBench(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub = root.add_subcommand("bench", "Measure the headless real-time factor");
  sub->add_option("--world", o->world, "world to fly")->capture_default_str();
  sub->add_option("--pilot", o->pilot, "pilot")->capture_default_str();
  sub->add_option("--trials", o->trials, "trials per configuration")->check(IntRangeCheck(1, 10000))->capture_default_str();
  sub->add_option("--seed", o->seed, "first seed")->check(SeedCheck())->capture_default_str();
  sub->footer("Example: skystop bench --trials 3   (the real-time factors of the README)");
  commands->push_back({sub, [o] { return Bench(*o); }});
}

}  // namespace skystop::app
