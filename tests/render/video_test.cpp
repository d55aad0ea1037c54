// Video capture: an MP4 that ffprobe reads back with the right codec, size and frame count;
// PNG frame directories; bad arguments rejected up front; nothing partial left behind.
#include "engine/errors.h"
#include "engine/render/image_io.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/video.h"
#include "tests/render/test_worlds.h"

#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace skystop::render {
namespace {

/// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/skystop-render-test-XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    const std::string cmd = "rm -rf '" + path_ + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cannot remove %s\n", path_.c_str());
  }
  const std::string& path() const { return path_; }
  std::vector<std::string> List(const std::string& sub = "") const {
    std::vector<std::string> out;
    if (DIR* d = ::opendir((path_ + sub).c_str())) {
      while (dirent* e = ::readdir(d))
        if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") out.push_back(e->d_name);
      ::closedir(d);
    }
    return out;
  }

 private:
  std::string path_;
};

std::string Shell(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  ::pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

/// Frames of the vehicle flying along x through the small world, rendered offscreen.
std::vector<std::vector<uint8_t>> Frames(int w, int h, int n) {
  static const World world = test::SmallWorld();
  OffscreenRenderer r(w, h);
  CameraRig rig;
  std::vector<std::vector<uint8_t>> out;
  for (int k = 0; k < n; ++k) {
    FrameInput in = StartPose(world);
    in.t = k / 10.0;
    in.p_W += Eigen::Vector3d(1.5 * in.t, 0, 0);
    in.rotor_angle = {in.t * 40, -in.t * 40, in.t * 40, -in.t * 40};
    SceneOptions so;
    so.width = w;
    so.height = h;
    Scene s;
    BuildScene(in, rig.Update(in, static_cast<float>(w) / h), so, &s);
    out.push_back(r.Render(s));
  }
  return out;
}

TEST(Video, ShortCaptureIsAnH264Mp4WithTheRightSizeAndFrameCount) {
  TempDir dir;
  const std::string mp4 = dir.path() + "/clip.mp4";
  VideoOptions o;
  o.path = mp4;
  o.width = 160;
  o.height = 120;
  o.fps = 10;
  int64_t progress = 0;
  {
    VideoWriter v(o);
    v.set_progress([&](int64_t n) { progress = n; });
    for (const auto& f : Frames(160, 120, 12)) v.Write(f.data());
    v.Finish();
    EXPECT_EQ(v.frames_written(), 12);
  }
  EXPECT_EQ(progress, 12);
  EXPECT_EQ(dir.List(), std::vector<std::string>{"clip.mp4"});  // no temp or log left
  const std::string probe = Shell(
      "ffprobe -v error -count_frames -select_streams v:0 "
      "-show_entries stream=codec_name,width,height,pix_fmt,nb_read_frames -of csv=p=0 '" + mp4 + "'");
  EXPECT_EQ(probe, "h264,160,120,yuv420p,12");
}

TEST(Video, DestroyedWithoutFinishLeavesNothing) {
  TempDir dir;
  VideoOptions o;
  o.path = dir.path() + "/aborted.mp4";
  o.width = 160;
  o.height = 120;
  {
    VideoWriter v(o);
    for (const auto& f : Frames(160, 120, 4)) v.Write(f.data());
  }
  EXPECT_TRUE(dir.List().empty());
}

TEST(Video, EncoderFailureThrowsAndLeavesNothing) {
  TempDir dir;
  VideoOptions o;
  o.path = dir.path() + "/bad.mp4";
  o.width = 160;
  o.height = 120;
  o.preset = "no-such-preset";  // ffmpeg starts, then refuses
  const auto frames = Frames(160, 120, 3);
  EXPECT_THROW(
      {
        VideoWriter v(o);
        for (int k = 0; k < 50; ++k) v.Write(frames[k % 3].data());
        v.Finish();
      },
      std::runtime_error);
  EXPECT_TRUE(dir.List().empty());
}

TEST(Video, FramesDirectoryHoldsOnePngPerFrame) {
  TempDir dir;
  VideoOptions o;
  o.path = dir.path() + "/frames";
  o.frames_dir = true;
  o.width = 160;
  o.height = 120;
  const auto frames = Frames(160, 120, 3);
  {
    VideoWriter v(o);
    for (const auto& f : frames) v.Write(f.data());
    v.Finish();
  }
  EXPECT_EQ(dir.List(), std::vector<std::string>{"frames"});
  auto names = dir.List("/frames");
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names, (std::vector<std::string>{"frame_000000.png", "frame_000001.png", "frame_000002.png"}));
  RgbImage img;
  ASSERT_TRUE(ReadPng(o.path + "/frame_000002.png", &img));
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
  EXPECT_TRUE(img.rgb == frames[2]);
}

TEST(Video, BadArgumentsThrowInputErrorAndLeaveNoFile) {
  TempDir dir;
  auto opts = [&](const std::string& name) {
    VideoOptions o;
    o.path = dir.path() + "/" + name;
    o.width = 160;
    o.height = 120;
    return o;
  };
  VideoOptions o = opts("odd.mp4");
  o.width = 161;
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("small.mp4");
  o.height = 8;
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("huge.mp4");
  o.width = 8000;
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("fps0.mp4");
  o.fps = 0;
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("fpsnan.mp4");
  o.fps = std::nan("");
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("noffmpeg.mp4");
  o.ffmpeg = "skystop-no-such-ffmpeg";
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("x.mp4");
  o.path = dir.path() + "/missing-dir/x.mp4";
  EXPECT_THROW(VideoWriter v(o), InputError);
  o = opts("");
  o.path = dir.path();  // a directory, not a file
  EXPECT_THROW(VideoWriter v(o), InputError);
  if (::geteuid() != 0) {  // root may write anywhere
    const std::string ro = dir.path() + "/ro";
    ::mkdir(ro.c_str(), 0555);
    o = opts("ro/x.mp4");
    EXPECT_THROW(VideoWriter v(o), InputError);
    ::rmdir(ro.c_str());
  }
  // A frames directory that already holds files is refused.
  const std::string full = dir.path() + "/full";
  ::mkdir(full.c_str(), 0755);
  std::fclose(std::fopen((full + "/keep.txt").c_str(), "w"));
  o = opts("full");
  o.frames_dir = true;
  EXPECT_THROW(VideoWriter v(o), InputError);
  EXPECT_EQ(dir.List(), std::vector<std::string>{"full"});
  EXPECT_EQ(dir.List("/full"), std::vector<std::string>{"keep.txt"});
}

}  // namespace
}  // namespace skystop::render
