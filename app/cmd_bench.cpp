// `skystop bench`: the headless real-time factor (simulated seconds per wall second) of
// trials on one core, physics and control alone and with sensing, mapping and safety on;
// then the two costs of a scan timed apart (the raycasts against the true world and the map
// update), and how far the whole trial and the map update are from their limits.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/io.h"
#include "app/report.h"
#include "app/trial_frame.h"
#include "engine/errors.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"
#include "engine/trial.h"
#include "safety/stop_planner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

namespace skystop::app {
namespace {

struct BenchOptions {
  std::string world = "forest", pilot = "operator";
  int trials = 3;
  uint64_t seed = 1;
  bool capture = false;
  int capture_s = 5;  ///< --capture-seconds: the length of the captured stretch
  int plan_trials = 0;  ///< --plans: trials per arena whose stops are replayed
};

/// What an interrupted bench keeps: it writes no file.
constexpr const char* kBenchKept = "the benchmark writes no file; nothing was measured to the end";

struct Figure {
  double sim_s = 0, wall_s = 0, map_us = 0;
  long steps = 0;
};

Figure Measure(const BenchOptions& o, safety::Method m, bool sensing) {
  Figure f;
  for (int i = 0; i < o.trials; ++i) {
    ThrowIfInterrupted(kBenchKept);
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
    ThrowIfInterrupted(kBenchKept);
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

/// Offscreen capture at one size, and its two parts alone: the scenes of the first
/// --capture-seconds (5 by default) of the bench
/// trial (30 fps, safety on, with its overlay) rendered only; the same number of frames
/// encoded only (H.264 by ffmpeg, on the writer's thread as in a capture); and both, as
/// `run --video` does them. Frames per second of each.
struct CaptureFps {
  double render = 0, encode = 0, capture = 0;
};

CaptureFps MeasureCapture(const BenchOptions& o, int w, int h) {
  const TrialConfig cfg = MakeTrialConfig(o.world, o.pilot, safety::Method::kOn, o.seed, 0);
  Trial trial(cfg);
  const int kFrames = 30 * o.capture_s;
  std::vector<render::Scene> scenes(kFrames);
  render::CameraRig rig;
  render::SceneOptions so;
  so.width = w;
  so.height = h;
  std::vector<Eigen::Vector3d> track;
  for (int k = 0; k < kFrames; ++k) {
    ThrowIfInterrupted(kBenchKept);
    while (!trial.Done() && trial.t() + 1e-9 < k / 30.0) trial.Step();
    track.push_back(trial.body().p_W);
    render::FrameInput in = TrialFrame(trial);
    in.track_W = &track;
    render::BuildScene(in, rig.Update(in, static_cast<float>(w) / static_cast<float>(h)), so, &scenes[k]);
  }
  render::OffscreenRenderer renderer(w, h);
  renderer.Render(scenes[0]);  // warm: shaders, the shadow map
  CaptureFps f;
  std::vector<std::vector<uint8_t>> frames;
  long t0 = WallMicros();
  for (int k = 0; k < kFrames; ++k) {
    const std::vector<uint8_t>& rgb = renderer.Render(scenes[k]);
    if (k % 10 == 0) frames.push_back(rgb);  // a tenth of them, distinct, for the encode-only pass
  }
  f.render = kFrames / std::max(1e-9, (WallMicros() - t0) * 1e-6);
  const std::string path = "/tmp/skystop-bench-capture-" + std::to_string(::getpid()) + ".mp4";
  auto encode = [&](bool render_too) {
    render::VideoOptions vo;
    vo.path = path;
    vo.width = w;
    vo.height = h;
    vo.fps = 30;
    render::VideoWriter v(vo);
    const long a = WallMicros();
    for (int k = 0; k < kFrames; ++k) {
      ThrowIfInterrupted(kBenchKept);  // the writer's destructor removes its temporary
      v.Write(render_too ? renderer.Render(scenes[k]).data() : frames[static_cast<size_t>(k) % frames.size()].data());
    }
    v.Finish();
    ::unlink(path.c_str());
    return kFrames / std::max(1e-9, (WallMicros() - a) * 1e-6);
  };
  f.encode = encode(false);
  f.capture = encode(true);
  return f;
}

/// One stop of a real trial, its supervisor step replayed from the state and map it was
/// issued from: the whole step (what plan_time_us times in a trial) and its plan's phases.
struct PlanReplay {
  double first_us = 0, median_us = 0;  ///< the first replay; the median of kPlanReplays
  safety::PlanProfile phases;          ///< of the median replay
};
constexpr int kPlanReplays = 5;

/// Flies `trials` trials of `world` with safety on; at each stop issued, replays the
/// supervisor's step kPlanReplays times from a copy of the supervisor as it was, with the
/// state it saw, the pilot's command and the map of that step.
std::vector<PlanReplay> ReplayPlans(const BenchOptions& o, const std::string& world) {
  using Clock = std::chrono::steady_clock;
  std::vector<PlanReplay> out;
  for (int i = 0; i < o.plan_trials; ++i) {
    ThrowIfInterrupted(kBenchKept);
    const TrialConfig cfg = MakeTrialConfig(world, o.pilot, safety::Method::kOn, o.seed + i, 0);
    std::vector<double> stop_t;
    {
      Trial first(cfg);
      first.RunToEnd();
      for (const StopEvent& e : first.Summary().stops) stop_t.push_back(e.record.t);
    }
    Trial trial(cfg);
    for (const double ts : stop_t) {
      while (!trial.Done() && trial.t() < ts - 0.5 * trial.dt()) trial.Step();
      if (trial.Done()) break;
      const safety::Supervisor before = trial.supervisor();
      const safety::VehicleState seen = trial.vehicle_state();
      const double t = trial.t();
      const size_t stops = trial.Summary().stops.size();
      trial.Step();
      if (trial.Summary().stops.size() != stops + 1)
        throw std::runtime_error("bench --plans: the second flight of " + world + " seed " +
                                 std::to_string(o.seed + i) + " did not stop where the first did");
      std::vector<std::pair<double, safety::PlanProfile>> reps;
      for (int r = 0; r < kPlanReplays; ++r) {
        safety::Supervisor s = before;
        safety::PlanProfile prof;
        s.SetPlanProfile(&prof);
        const Clock::time_point c0 = Clock::now();
        const safety::SupervisorOutput step = s.Step(t, seen, trial.pilot_command(), trial.map());
        const double us = std::chrono::duration<double, std::micro>(Clock::now() - c0).count();
        if (!step.stop_issued) throw std::runtime_error("bench --plans: a replayed step did not stop");
        reps.emplace_back(us, prof);
      }
      PlanReplay p;
      p.first_us = reps.front().first;
      std::sort(reps.begin(), reps.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      p.median_us = reps[kPlanReplays / 2].first;
      p.phases = reps[kPlanReplays / 2].second;
      out.push_back(p);
    }
  }
  return out;
}

/// The replayed stops of both arenas: the step's median, p99 and worst, then per phase the
/// mean and p99 (microseconds), and the rest of the step (the monitor, the records).
void PrintPlans(const BenchOptions& o) {
  std::printf("\nstop plans of real trials (%d trial(s) per arena, safety on, seeds from %llu; each stop's\n"
              "supervisor step replayed %d times from its state and map; us, wall clock):\n",
              o.plan_trials, static_cast<unsigned long long>(o.seed), kPlanReplays);
  std::printf("  %-10s %6s %8s %8s %8s %10s %10s   %s\n", "arena", "stops", "median", "p99", "worst",
              "p99 first", "worst first", "(limits: p99 1000, worst 2000)");
  struct Phase {
    const char* name;
    double safety::PlanProfile::*field;
  };
  const Phase phases[] = {{"local obstacle set", &safety::PlanProfile::gather},
                          {"escape grid + map queries", &safety::PlanProfile::grid},
                          {"sampling", &safety::PlanProfile::sampling},
                          {"candidates: duration + feasibility", &safety::PlanProfile::solve},
                          {"candidates: collision checks", &safety::PlanProfile::collision},
                          {"fallback", &safety::PlanProfile::fallback}};
  for (const char* world : {"forest", "warehouse"}) {
    const std::vector<PlanReplay> r = ReplayPlans(o, world);
    std::vector<double> med, first;
    for (const PlanReplay& p : r) med.push_back(p.median_us), first.push_back(p.first_us);
    const double worst = med.empty() ? 0 : *std::max_element(med.begin(), med.end());
    const double worst_first = first.empty() ? 0 : *std::max_element(first.begin(), first.end());
    std::printf("  %-10s %6zu %8.0f %8.0f %8.0f %10.0f %10.0f\n", world, r.size(), Percentile(med, 0.5),
                Percentile(med, 0.99), worst, Percentile(first, 0.99), worst_first);
    double cands = 0, fallbacks = 0, points = 0;
    for (const PlanReplay& p : r)
      cands += p.phases.candidates, fallbacks += p.phases.fallbacks, points += p.phases.points;
    const double n = static_cast<double>(std::max<size_t>(1, r.size()));
    std::printf("    %-36s %10s %10s   (per stop: %.2f candidates, %.0f obstacle points; %.0f fallbacks)\n",
                "phase", "mean", "p99", cands / n, points / n, fallbacks);
    auto row = [&](const char* name, const std::vector<double>& v) {  // mean and p99
      double sum = 0;
      for (double x : v) sum += x;
      std::printf("    %-36s %10.1f %10.1f\n", name, sum / n, Percentile(v, 0.99));
    };
    for (const Phase& ph : phases) {
      std::vector<double> v;
      for (const PlanReplay& p : r) v.push_back(p.phases.*ph.field * 1e6);
      row(ph.name, v);
    }
    std::vector<double> rest;
    for (const PlanReplay& p : r) rest.push_back(p.median_us - p.phases.Total() * 1e6);
    row("rest of the step (monitor, records)", rest);
  }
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
    if (o.capture) {
      std::printf("\noffscreen capture (%d s of the bench trial, safety on, 30 fps; fps, wall clock):\n", o.capture_s);
      std::printf("  %-12s %10s %12s %12s %22s %22s\n", "size", "capture", "render only", "encode only",
                  "render / capture", "encode / capture");
      for (const auto& [w, h] : {std::pair<int, int>{640, 480}, std::pair<int, int>{1280, 720}}) {
        const CaptureFps f = MeasureCapture(o, w, h);
        char size[24];
        std::snprintf(size, sizeof size, "%dx%d", w, h);
        std::printf("  %-12s %10.1f %12.1f %12.1f %18.2fx (1x) %18.2fx (1x)\n", size, f.capture, f.render, f.encode,
                    f.render / std::max(f.capture, 1e-9), f.encode / std::max(f.capture, 1e-9));
      }
      std::printf("  (capture runs render and encode at once on two cores: its limit is the slower of the two)\n");
    }
    if (o.plan_trials > 0) PrintPlans(o);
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
  sub->add_flag("--capture", o->capture, "also time offscreen capture at 640x480 and 1280x720, and its render and encode apart");
  sub->add_option("--capture-seconds", o->capture_s, "with --capture: seconds of the trial captured at 30 fps")
      ->check(IntRangeCheck(1, 600))->capture_default_str();
  sub->add_option("--plans", o->plan_trials,
                  "also replay the stop plans of N trials per arena (forest, warehouse), timed by phase")
      ->check(IntRangeCheck(0, 10000));
  sub->footer("Example: skystop bench --trials 3   (the real-time factors of docs/performance.md)\n"
              "         skystop bench --trials 1 --capture\n"
              "         skystop bench --trials 1 --plans 20");
  commands->push_back({sub, [o] { return Bench(*o); }});
}

}  // namespace skystop::app
