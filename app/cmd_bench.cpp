// `skystop bench`: the headless real-time factor (simulated seconds per wall second) of
// trials on one core, physics and control alone and with sensing, mapping and safety on.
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
    for (const Row& r : rows) {
      const Figure f = Measure(o, r.m, r.sensing);
      std::printf("%-44s %10.1f %10.3f %12.1f %14.0f\n", r.name, f.sim_s, f.wall_s,
                  f.sim_s / std::max(f.wall_s, 1e-9), f.steps / std::max(f.wall_s, 1e-9));
    }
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
  commands->push_back({sub, [o] { return Bench(*o); }});
}

}  // namespace skystop::app
