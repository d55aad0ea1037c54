// Renderer throughput: offscreen frames per second of a forest-sized scene (120 trunks) at
// 640x480 and 1280x720, and end-to-end capture (scene build + render + readback + H.264
// encode by ffmpeg into /tmp). Targets: >= 60 fps at 640x480 and >= 30 fps at 1280x720
// end to end. items_per_second is frames per second.
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"
#include "tests/render/test_worlds.cpp"  // the hand-built forest (keeps the bench self-contained)

#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <memory>
#include <string>

namespace skystop::render {
namespace {

const World& Forest() {
  static const World w = test::ForestWorld(120);
  return w;
}

/// The vehicle weaving through the forest at frame k (30 fps sim time), with a HUD.
FrameInput Pose(int k) {
  FrameInput in = StartPose(Forest());
  in.t = k / 30.0;
  in.p_W = Eigen::Vector3d(-3 + 2.0 * in.t, 1.5 * std::sin(0.5 * in.t), 1.5);
  in.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * std::cos(0.5 * in.t), Eigen::Vector3d::UnitZ()));
  for (int r = 0; r < 4; ++r) in.rotor_angle[r] = (r % 2 ? -1 : 1) * 300.0 * in.t;
  in.speed = 2.0;
  in.has_safety = true;
  in.safety_mode = "on";
  in.c_stop_min = 1.0 + 0.5 * std::sin(in.t);
  return in;
}

/// CPU time (ms) of this process (all threads, llvmpipe's included) or of reaped children (ffmpeg).
double CpuMs(int who) {
  rusage u;
  getrusage(who, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

std::unique_ptr<OffscreenRenderer> MakeRenderer(benchmark::State& state, int w, int h) {
  GlRendererOptions go;
  go.samples = static_cast<int>(state.range(2));
  return std::make_unique<OffscreenRenderer>(w, h, go);
}

void BM_Render(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  auto r = MakeRenderer(state, w, h);
  SceneOptions so;
  so.width = w;
  so.height = h;
  CameraRig rig;
  Scene scene;
  int k = 0;
  const double c0 = CpuMs(RUSAGE_SELF);
  for (auto _ : state) {
    const FrameInput in = Pose(k++);
    BuildScene(in, rig.Update(in, static_cast<float>(w) / h), so, &scene);
    benchmark::DoNotOptimize(r->Render(scene).data());
  }
  state.SetItemsProcessed(state.iterations());
  // Load-independent cost: on an idle 2-core machine fps is about 2000 / cpu_ms_per_frame.
  state.counters["cpu_ms_per_frame"] = (CpuMs(RUSAGE_SELF) - c0) / static_cast<double>(state.iterations());
}

void BM_Capture(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int frames = 150;  // 5 s of video per iteration, Finish() included
  auto r = MakeRenderer(state, w, h);
  SceneOptions so;
  so.width = w;
  so.height = h;
  const std::string path = "/tmp/skystop-bench-" + std::to_string(::getpid()) + ".mp4";
  const double c0 = CpuMs(RUSAGE_SELF), f0 = CpuMs(RUSAGE_CHILDREN);
  for (auto _ : state) {
    VideoOptions vo;
    vo.path = path;
    vo.width = w;
    vo.height = h;
    vo.fps = 30;
    VideoWriter v(vo);
    CameraRig rig;
    Scene scene;
    for (int k = 0; k < frames; ++k) {
      const FrameInput in = Pose(k);
      BuildScene(in, rig.Update(in, static_cast<float>(w) / h), so, &scene);
      v.Write(r->Render(scene).data());
    }
    v.Finish();
  }
  ::unlink(path.c_str());
  state.SetItemsProcessed(state.iterations() * frames);
  const double n = static_cast<double>(state.iterations() * frames);
  state.counters["cpu_ms_per_frame"] = (CpuMs(RUSAGE_SELF) - c0) / n;
  state.counters["ffmpeg_cpu_ms_per_frame"] = (CpuMs(RUSAGE_CHILDREN) - f0) / n;
}

// Args: width, height, MSAA samples (0: the default renderer, no MSAA).
BENCHMARK(BM_Render)->Args({640, 480, 0})->Args({1280, 720, 0})->Args({640, 480, 4})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Capture)->Args({640, 480, 0})->Args({1280, 720, 0})
    ->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();

}  // namespace
}  // namespace skystop::render

BENCHMARK_MAIN();
