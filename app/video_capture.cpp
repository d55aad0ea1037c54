// Offscreen video capture of a trial: one frame whenever sim time passes the next 1/fps
// (deterministic), drawn by the shared GL renderer into an OSMesa buffer with the safety
// module's reasoning, and piped to ffmpeg (H.264, yuv420p) on a writer thread so that
// rendering and encoding overlap on the two cores.
#include "app/video_capture.h"

#include "app/io.h"
#include "app/trial_frame.h"

#include "engine/errors.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"

#include <cmath>
#include <cstdio>

namespace skystop::app {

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
};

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
  m.rig = render::CameraRig(m.mode);
  render::VideoOptions vo;
  vo.path = o.mp4.empty() ? o.frames_dir : o.mp4;
  vo.frames_dir = o.mp4.empty();
  vo.width = m.w;
  vo.height = m.h;
  vo.fps = o.fps;
  m.writer = std::make_unique<render::VideoWriter>(vo);  // checks ffmpeg, paths, size up front
  m.renderer = std::make_unique<render::OffscreenRenderer>(m.w, m.h);
  m.expected = static_cast<long>(std::ceil(trial.config().max_time * o.fps)) + 1;
}

VideoCapture::~VideoCapture() = default;  // the writer aborts (and cleans up) unless finished

namespace {

render::FrameInput Input(const Trial& trial, const std::vector<Eigen::Vector3d>* track,
                         const std::vector<Eigen::Vector3f>* voxels) {
  render::FrameInput in = TrialFrame(trial);
  in.voxels_W = voxels;
  in.track_W = track;
  char line[160];
  const double goal = (trial.world().goal_W - trial.body().p_W).norm();
  // (the world's name, the time and the speed are the HUD's own first lines)
  std::snprintf(line, sizeof line, "pilot %s   seed %llu   goal in %.1f m", trial.Summary().pilot.c_str(),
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
  // The floor fills the map and hides the ground: draw what stands on it.
  const std::vector<Eigen::Vector3f>& occ = trial.map().OccupiedCentres();
  for (; m.voxels_seen < occ.size(); ++m.voxels_seen)
    if (occ[m.voxels_seen].z() > 0.25f) m.voxels.push_back(occ[m.voxels_seen]);
  render::FrameInput in = Input(trial, &m.track, &m.voxels);
  in.legend = m.opt.legend;
  const render::Camera cam = m.rig.Update(in, static_cast<float>(m.w) / static_cast<float>(m.h));
  render::SceneOptions so;
  so.width = m.w;
  so.height = m.h;
  render::BuildScene(in, cam, so, &m.scene);
  m.writer->Write(m.renderer->Render(m.scene).data());
  ++m.frames;
  if (m.opt.progress && m.frames % 30 == 0)
    std::fprintf(stderr, "\rvideo: %ld frames (sim t %.1f s)   ", m.frames, trial.t());
}

void VideoCapture::Finish() {
  Impl& m = *impl_;
  // Hold the last frame for half a second so the outcome can be read.
  const long hold = std::lround(0.5 * m.opt.fps);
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
