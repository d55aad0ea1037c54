// Offscreen video capture of a trial: one frame whenever sim time passes the next 1/fps
// (deterministic), drawn by the shared GL renderer into an OSMesa buffer with the safety
// module's reasoning, and piped to ffmpeg (H.264, yuv420p) on a writer thread so that
// rendering and encoding overlap on the two cores.
#include "app/video_capture.h"

#include "app/commands.h"
#include "app/io.h"
#include "app/trial_frame.h"

#include "engine/errors.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace skystop::app {

void AddVideoFlags(CLI::App* sub, VideoOptions* vo) {
  sub->add_option("--size,--video-size", vo->size, "video size WxH")->capture_default_str();
  sub->add_option("--fps", vo->fps, "video frames per second of sim time")->capture_default_str();
  sub->add_option("--camera", vo->camera, "follow | close | fpv | fpv-level | top")->capture_default_str();
  sub->add_option("--top-window", vo->top_window,
                  "the top camera's window in metres, centred on the vehicle (0: the whole arena)")
      ->capture_default_str();
  sub->add_flag("--legend", vo->legend, "draw the legend of the safety overlay's symbols");
  sub->add_option("--from", vo->from, "render from this sim time (s)");
  sub->add_option("--to", vo->to, "render up to this sim time (s)");
  sub->add_option("--around-stops", vo->around_stops,
                  "render only the time from S s before each safety stop to S s after its hand-back");
  sub->add_option("--x264-preset", vo->preset,
                  "H.264 speed preset: ultrafast .. placebo (slower: smaller files at the same --crf)")
      ->capture_default_str();
  sub->add_option("--crf", vo->crf, "H.264 quality, 0..51 (lower: better, bigger)")->capture_default_str();
}

struct VideoCapture::Impl {
  VideoOptions opt;
  render::CameraMode mode;
  int w = 0, h = 0;
  std::unique_ptr<render::OffscreenRenderer> renderer;
  std::unique_ptr<render::VideoWriter> writer;
  render::CameraRig rig;
  render::Scene scene;
  std::vector<Eigen::Vector3d> track;
  std::vector<Eigen::Vector3f> voxels;  ///< observed occupied cells above the floor
  size_t voxels_seen = 0;
  double next_t = 0;
  long frames = 0;
  long expected = 0;
  std::vector<std::pair<double, double>> windows;  ///< sim time rendered, sorted, disjoint
  GuidanceCache guidance;
  double max_time = 0;
  double started_wall = 0;

  bool InWindow(double t) const {
    for (const auto& w : windows)
      if (t >= w.first - 1e-9 && t <= w.second + 1e-9) return true;
    return false;
  }
  /// Frames Finish() adds, holding the last one so that the outcome can be read (0.5 s).
  long HoldFrames() const { return std::lround(0.5 * opt.fps); }
  /// At most this many frames in all: the windows over the time limit, and the hold.
  long Expected() const {
    double span = 0;
    for (const auto& w : windows) span += std::max(0.0, std::min(w.second, max_time) - w.first);
    return static_cast<long>(std::ceil(span * opt.fps)) + 1 + HoldFrames();
  }
};

namespace {
double WallSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

VideoCapture::VideoCapture(const VideoOptions& o, const Trial& trial) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = o;
  if (!o.mp4.empty() && !o.frames_dir.empty())
    throw InputError("--video and --frames: give one of them, not both");
  if (!o.mp4.empty()) RequireExtension(o.mp4, "--video", ".mp4", "an MP4 video (H.264)");
  m.mode = render::ParseCameraMode(o.camera, "--camera");
  render::ParseVideoSize(o.size, &m.w, &m.h, "--video-size");
  if (!(o.fps > 0) || o.fps > 240 || !std::isfinite(o.fps)) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", o.fps);
    throw InputError(std::string("--fps: expected frames per second in (0, 240], got ") + got);
  }
  if (!(o.top_window >= 0 && o.top_window <= 1000))
    throw InputError("--top-window: expected metres in [0, 1000] (0: the whole arena), got " + std::to_string(o.top_window));
  if (!(o.from >= 0) || !std::isfinite(o.from))
    throw InputError("--from: expected a sim time in seconds >= 0, got " + std::to_string(o.from));
  if (!(o.to > o.from)) throw InputError("--to: expected a sim time after --from (" + std::to_string(o.from) + " s)");
  if (!(o.around_stops >= 0 && o.around_stops <= 60))
    throw InputError("--around-stops: expected seconds in (0, 60], got " + std::to_string(o.around_stops));
  m.rig = render::CameraRig(m.mode);
  m.rig.set_top_window(o.top_window);
  m.windows = {{o.from, o.to}};
  m.max_time = trial.config().max_time;
  render::VideoOptions vo;
  vo.path = o.mp4.empty() ? o.frames_dir : o.mp4;
  vo.frames_dir = o.mp4.empty();
  vo.width = m.w;
  vo.height = m.h;
  vo.fps = o.fps;
  vo.preset = o.preset;
  vo.crf = o.crf;
  m.writer = std::make_unique<render::VideoWriter>(vo);  // checks ffmpeg, paths, size up front
  m.renderer = std::make_unique<render::OffscreenRenderer>(m.w, m.h);
  m.expected = m.Expected();
  m.started_wall = WallSeconds();
}

void VideoCapture::AroundStops(const TrialSummary& flown) {
  Impl& m = *impl_;
  if (flown.stops.empty())
    throw InputError("--around-stops: the trial has no safety stops (safety " + flown.safety + "): nothing to render");
  std::vector<std::pair<double, double>> w;
  const double s = m.opt.around_stops;
  for (const StopEvent& e : flown.stops) {
    const double end = std::isfinite(e.cost.handback_t) ? e.cost.handback_t : flown.time_s;
    const double a = std::max(m.opt.from, e.record.t - s), b = std::min(m.opt.to, end + s);
    if (b <= a) continue;
    if (!w.empty() && a <= w.back().second) w.back().second = std::max(w.back().second, b);
    else w.push_back({a, b});
  }
  if (w.empty()) throw InputError("--around-stops: no stop lies within --from .. --to");
  m.windows = w;
  m.expected = m.Expected();
}

VideoCapture::~VideoCapture() = default;  // the writer aborts (and cleans up) unless finished

namespace {

render::FrameInput Input(const Trial& trial, const std::vector<Eigen::Vector3d>* track,
                         const std::vector<Eigen::Vector3f>* voxels, GuidanceCache* cache,
                         const std::string& operator_name) {
  render::FrameInput in = TrialFrame(trial, cache);
  in.voxels_W = voxels;
  in.track_W = track;
  char line[160];
  const double goal = (trial.world().goal_W - trial.body().p_W).norm();
  // (the world's name, the time and the speed are the HUD's own first lines)
  std::snprintf(line, sizeof line, "%s   seed %llu   goal in %.1f m",
                FlownBy(trial.Summary().pilot, operator_name).c_str(),
                static_cast<unsigned long long>(trial.config().seed), goal);
  in.hud_lines.push_back(line);
  if (trial.Done()) in.hud_lines.push_back("outcome: " + trial.Summary().outcome);
  return in;
}

}  // namespace

void VideoCapture::Frame(const Trial& trial) {
  Impl& m = *impl_;
  if (trial.t() + 1e-9 < m.next_t) return;
  m.next_t += 1.0 / m.opt.fps;
  m.track.push_back(trial.body().p_W);
  if (!m.InWindow(trial.t())) return;  // the track and the map go on; no picture
  // The floor fills the map and hides the ground: draw what stands on it.
  const std::vector<Eigen::Vector3f>& occ = trial.map().OccupiedCentres();
  for (; m.voxels_seen < occ.size(); ++m.voxels_seen)
    if (occ[m.voxels_seen].z() > 0.25f) m.voxels.push_back(occ[m.voxels_seen]);
  render::FrameInput in = Input(trial, &m.track, &m.voxels, &m.guidance, m.opt.operator_name);
  in.legend = m.opt.legend;
  const render::Camera cam = m.rig.Update(in, static_cast<float>(m.w) / static_cast<float>(m.h));
  render::SceneOptions so;
  so.width = m.w;
  so.height = m.h;
  render::BuildScene(in, cam, so, &m.scene);
  m.writer->Write(m.renderer->Render(m.scene).data());
  ++m.frames;
  if (m.opt.progress && m.frames % 30 == 0) {
    // Frames of the windows over the trial's time limit (it may end sooner: an upper bound).
    const long total = std::max(m.expected, m.frames);
    const double rate = m.frames / std::max(1e-6, WallSeconds() - m.started_wall);
    std::fprintf(stderr, "\rvideo: frame %ld of at most %ld (sim t %.1f s of %.0f), about %.0f s left   ", m.frames,
                 total, trial.t(), m.max_time, static_cast<double>(total - m.frames) / std::max(rate, 1e-6));
  }
}

void VideoCapture::Finish() {
  Impl& m = *impl_;
  const long hold = m.HoldFrames();
  if (m.frames > 0)
    for (long i = 0; i < hold; ++i) m.writer->Write(m.renderer->rgb().data());
  try {
    m.writer->Finish();
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("video encoding failed: ") + e.what());
  }
  if (m.opt.progress)
    std::fprintf(stderr, "\rvideo: %ld frames written to %s\n", m.frames + (m.frames ? hold : 0),
                 (m.opt.mp4.empty() ? m.opt.frames_dir : m.opt.mp4).c_str());
}

}  // namespace skystop::app
