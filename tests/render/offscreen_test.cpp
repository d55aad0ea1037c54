// Offscreen rendering (OSMesa): pictures agree with the camera model, match a small golden
// image, and are identical for identical inputs.
#include "engine/render/gl_renderer.h"
#include "engine/render/image_io.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "tests/render/test_worlds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>

namespace skystop::render {
namespace {

struct Stats {
  double r = 0, g = 0, b = 0;
};

/// Mean colour of the (2k+1)^2 block around pixel (x, y).
Stats Mean(const std::vector<uint8_t>& rgb, int w, int h, int x, int y, int k) {
  Stats s;
  int n = 0;
  for (int j = std::max(0, y - k); j <= std::min(h - 1, y + k); ++j)
    for (int i = std::max(0, x - k); i <= std::min(w - 1, x + k); ++i) {
      const uint8_t* p = &rgb[(static_cast<size_t>(j) * w + i) * 3];
      s.r += p[0];
      s.g += p[1];
      s.b += p[2];
      ++n;
    }
  s.r /= n;
  s.g /= n;
  s.b /= n;
  return s;
}

double Dist(const Stats& a, const Stats& b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

SceneOptions Bare(int w, int h) {
  SceneOptions so;
  so.width = w;
  so.height = h;
  so.hud = false;
  so.minimap = false;
  return so;
}

// One renderer for the whole suite (context creation and shader compilation are the slow part).
OffscreenRenderer& Renderer640() {
  static auto* r = new OffscreenRenderer(640, 480);
  return *r;
}

TEST(Offscreen, FrameHasTheRequestedSizeAndIsNotBlank) {
  const World w = test::SmallWorld();
  const FrameInput in = StartPose(w);
  Scene s;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, 640.0f / 480.0f), Bare(640, 480), &s);
  const auto& rgb = Renderer640().Render(s);
  ASSERT_EQ(rgb.size(), 640u * 480u * 3u);
  // Sky at the top, ground at the bottom: they differ, and the sky is bluish.
  const Stats top = Mean(rgb, 640, 480, 320, 5, 4), bottom = Mean(rgb, 640, 480, 320, 470, 4);
  EXPECT_GT(top.b, top.r);
  EXPECT_GT(Dist(top, bottom), 30.0);
}

// Moves a box around the field of view: wherever the camera model projects its centre, the
// picture there differs from the same picture without the box (and only there).
TEST(Offscreen, ObstacleAppearsWhereTheCameraModelSaysItMust) {
  const int W = 640, H = 480;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(4, 0, 1.5), Eigen::Vector3d(5, 2.0, 2.2), Eigen::Vector3d(6, -2.5, 0.8)}) {
    World with = test::SmallWorld();
    with.obstacles.resize(1);  // just the box
    with.obstacles[0].origin_W = c;
    with.obstacles[0].size = Eigen::Vector3d(0.6, 0.6, 0.6);
    with.obstacles[0].tag = "box";
    World without = with;
    without.obstacles.clear();
    without.goal_W = with.goal_W = Eigen::Vector3d(-4, 0, 1.5);  // keep the goal out of view

    FrameInput in = StartPose(with);
    const Camera cam = MakeCamera(CameraMode::kFollow, in, static_cast<float>(W) / H);
    Eigen::Vector2f px;
    ASSERT_TRUE(ProjectToPixel(cam, W, H, c.cast<float>(), &px));
    ASSERT_TRUE(px.x() > 20 && px.x() < W - 20 && px.y() > 20 && px.y() < H - 20) << px.transpose();

    Scene s;
    BuildScene(in, cam, Bare(W, H), &s);
    const std::vector<uint8_t> a = Renderer640().Render(s);
    FrameInput in2 = StartPose(without);
    BuildScene(in2, cam, Bare(W, H), &s);
    const std::vector<uint8_t> b = Renderer640().Render(s);

    const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
    EXPECT_GT(Dist(Mean(a, W, H, x, y, 3), Mean(b, W, H, x, y, 3)), 40.0) << "box at " << c.transpose();
    // A far corner of the image is unaffected.
    const int fx = x < W / 2 ? W - 15 : 15, fy = y < H / 2 ? H - 15 : 15;
    EXPECT_LT(Dist(Mean(a, W, H, fx, fy, 3), Mean(b, W, H, fx, fy, 3)), 3.0);
  }
}

TEST(Offscreen, SameInputGivesIdenticalFrames) {
  const World w = test::ForestWorld(60);
  FrameInput in = StartPose(w);
  in.t = 1.25;
  in.rotor_angle = {0.1, 0.7, 1.9, 2.4};
  in.has_safety = true;
  in.c_stop_min = 0.8;
  SceneOptions so;
  so.width = 320;
  so.height = 240;
  Scene s1, s2;
  CameraRig rig1, rig2;
  BuildScene(in, rig1.Update(in, 320.0f / 240.0f), so, &s1);
  BuildScene(in, rig2.Update(in, 320.0f / 240.0f), so, &s2);
  OffscreenRenderer r1(320, 240), r2(320, 240);
  const std::vector<uint8_t> a = r1.Render(s1);
  const std::vector<uint8_t> a2 = r1.Render(s1);
  const std::vector<uint8_t> b = r2.Render(s2);
  EXPECT_TRUE(a == a2);
  EXPECT_TRUE(a == b);
}

TEST(Offscreen, ReducedRenderScaleKeepsThePictureAndTheHudSharp) {
  const World w = test::ForestWorld(60);
  FrameInput in = StartPose(w);
  in.hud_lines = {"HUD LINE FOR THE TEST"};
  SceneOptions so;
  so.width = 320;
  so.height = 240;
  so.minimap = false;
  Scene s;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, 320.0f / 240.0f), so, &s);
  GlRendererOptions half;
  half.render_scale = 0.5f;
  OffscreenRenderer full_r(320, 240), half_r(320, 240, half);
  const std::vector<uint8_t> full = full_r.Render(s);
  const std::vector<uint8_t> low = half_r.Render(s);
  ASSERT_EQ(full.size(), low.size());
  // The same picture, softer: a small mean difference, but not the identical image.
  double sum = 0;
  for (size_t i = 0; i < full.size(); ++i) sum += std::abs(int(full[i]) - int(low[i]));
  const double mad = sum / full.size();
  EXPECT_GT(mad, 0.2) << "the reduced scale changed nothing";
  EXPECT_LT(mad, 12.0) << "the reduced-scale picture is not the same picture";
  // The HUD text is drawn at full resolution: the text rows are identical where the HUD is.
  const Stats hud_full = Mean(full, 320, 240, 40, 14, 6), hud_low = Mean(low, 320, 240, 40, 14, 6);
  EXPECT_LT(Dist(hud_full, hud_low), 6.0);
}

TEST(Offscreen, CamerasAndOverlayChangeThePicture) {
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);
  safety::Diagnostics d;
  for (int i = 0; i <= 10; ++i) d.stop_path_W.push_back(w.start_W + Eigen::Vector3d(0.15 * i, 0.05 * i, 0));
  Scene s;
  std::vector<std::vector<uint8_t>> frames;
  for (CameraMode m : {CameraMode::kFollow, CameraMode::kFpv, CameraMode::kTop}) {
    BuildScene(in, MakeCamera(m, in, 640.0f / 480.0f), Bare(640, 480), &s);
    frames.push_back(Renderer640().Render(s));
  }
  EXPECT_FALSE(frames[0] == frames[1]);
  EXPECT_FALSE(frames[1] == frames[2]);
  // The stop path shows up in the follow view, where its midpoint projects (while stopping).
  in.diag = &d;
  in.state = safety::SupervisorState::kStopping;
  const Camera cam = MakeCamera(CameraMode::kFollow, in, 640.0f / 480.0f);
  BuildScene(in, cam, Bare(640, 480), &s);
  const std::vector<uint8_t> with = Renderer640().Render(s);
  Eigen::Vector2f px;
  ASSERT_TRUE(ProjectToPixel(cam, 640, 480, d.stop_path_W[5].cast<float>(), &px));
  EXPECT_GT(Dist(Mean(with, 640, 480, int(px.x()), int(px.y()), 1),
                 Mean(frames[0], 640, 480, int(px.x()), int(px.y()), 1)), 40.0);
}

// Frustum culling must be conservative: a long wall whose centre is far outside the view but
// which crosses it is still drawn; a box wholly behind the camera changes nothing.
TEST(Offscreen, CullingKeepsWhatCrossesTheViewAndDropsWhatIsBehind) {
  const int W = 640, H = 480;
  World base = test::SmallWorld();
  base.obstacles.clear();
  base.goal_W = Eigen::Vector3d(-4, 0, 1.5);
  const FrameInput in0 = StartPose(base);
  const Camera cam = MakeCamera(CameraMode::kFollow, in0, static_cast<float>(W) / H);
  Scene s;
  BuildScene(in0, cam, Bare(W, H), &s);
  const std::vector<uint8_t> empty = Renderer640().Render(s);

  // A 40 m wall across the view, 5 m ahead, centred 18 m to the side.
  World wall = base;
  Obstacle o;
  o.type = Obstacle::Type::kBox;
  o.origin_W = in0.p_W + Eigen::Vector3d(5, 18, 0);
  o.size = Eigen::Vector3d(0.3, 40, 3);
  o.tag = "wall";
  wall.obstacles = {o};
  FrameInput in1 = StartPose(wall);
  BuildScene(in1, cam, Bare(W, H), &s);
  const std::vector<uint8_t> with_wall = Renderer640().Render(s);
  Eigen::Vector2f px;
  ASSERT_TRUE(ProjectToPixel(cam, W, H, (in0.p_W + Eigen::Vector3d(5, 0, 0.3)).cast<float>(), &px));
  EXPECT_GT(Dist(Mean(with_wall, W, H, int(px.x()), int(px.y()), 3), Mean(empty, W, H, int(px.x()), int(px.y()), 3)),
            40.0)
      << "the wall crossing the view was culled";

  // A box 10 m behind the camera.
  World behind = base;
  // (small and low, so that its shadow stays behind the camera too)
  o.origin_W = cam.eye.cast<double>() - 10.0 * (cam.target - cam.eye).normalized().cast<double>();
  o.origin_W.z() = 0.15;
  o.size = Eigen::Vector3d(0.3, 0.3, 0.3);
  behind.obstacles = {o};
  FrameInput in2 = StartPose(behind);
  BuildScene(in2, cam, Bare(W, H), &s);
  EXPECT_TRUE(Renderer640().Render(s) == empty);
}

// The observed map is drawn as opaque squares where its voxels project, coloured by height,
// and hides what is behind it.
TEST(Offscreen, ObservedVoxelsShowWhereTheyProject) {
  const int W = 640, H = 480;
  World w = test::SmallWorld();
  w.obstacles.clear();
  w.goal_W = Eigen::Vector3d(-4, 0, 1.5);
  FrameInput in = StartPose(w);
  const Camera cam = MakeCamera(CameraMode::kFollow, in, static_cast<float>(W) / H);
  Scene s;
  BuildScene(in, cam, Bare(W, H), &s);
  const std::vector<uint8_t> none = Renderer640().Render(s);
  // A 1 m x 1 m patch of 0.1 m voxels 3 m ahead of the vehicle.
  std::vector<Eigen::Vector3f> vox;
  const Eigen::Vector3f c = (in.p_W + Eigen::Vector3d(3, 0, 0)).cast<float>();
  for (int i = -5; i <= 5; ++i)
    for (int k = -5; k <= 5; ++k) vox.push_back(c + Eigen::Vector3f(0, 0.1f * i, 0.1f * k));
  in.voxels_W = &vox;
  in.voxel_size = 0.1;
  BuildScene(in, cam, Bare(W, H), &s);
  const std::vector<uint8_t> with = Renderer640().Render(s);
  Eigen::Vector2f px;
  ASSERT_TRUE(ProjectToPixel(cam, W, H, c, &px));
  EXPECT_GT(Dist(Mean(with, W, H, int(px.x()), int(px.y()), 4), Mean(none, W, H, int(px.x()), int(px.y()), 4)), 40.0);
  EXPECT_TRUE(Renderer640().Render(s) == with);
}

// A 160x120 picture of the small world with HUD and minimap against a stored PNG.
// Regenerate (after an intended change, and look at it!) with SKYSTOP_UPDATE_GOLDEN=1.
TEST(Offscreen, MatchesTheGoldenImage) {
  const std::string golden = std::string(SKYSTOP_RENDER_DATA) + "/small_follow_160x120.png";
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);
  in.has_safety = true;
  in.safety_mode = "on";
  in.c_stop_min = 1.1;
  SceneOptions so;
  so.width = 160;
  so.height = 120;
  Scene s;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, 160.0f / 120.0f), so, &s);
  OffscreenRenderer r(160, 120);
  r.Render(s);
  if (const char* u = std::getenv("SKYSTOP_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    r.SavePng(golden);
    GTEST_SKIP() << "golden image rewritten: " << golden;
  }
  RgbImage ref;
  ASSERT_TRUE(ReadPng(golden, &ref)) << "missing " << golden << " (run with SKYSTOP_UPDATE_GOLDEN=1)";
  ASSERT_EQ(ref.width, 160);
  ASSERT_EQ(ref.height, 120);
  double sum = 0;
  for (size_t i = 0; i < ref.rgb.size(); ++i) sum += std::abs(int(ref.rgb[i]) - int(r.rgb()[i]));
  const double mad = sum / static_cast<double>(ref.rgb.size());
  EXPECT_LT(mad, 2.0) << "mean abs difference " << mad << " (of 255)";
}

}  // namespace
}  // namespace skystop::render
