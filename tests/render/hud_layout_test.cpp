// The HUD's layout, from the scene builder's own rectangles and from rendered pixels: the
// legend names everything the view draws and covers no text (result screens, banners, the
// HUD lines, the gauge) nor the minimap; the top camera's scale bar is its labelled length
// under the camera's projection; the C_stop gauge shows the stop's C_stop during a stop;
// while held, no observed voxel is drawn near the vehicle.
#include "engine/render/font.h"
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "tests/render/test_worlds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace skystop::render {
namespace {

// A text's box on screen: its real width in the HUD font (the estimate's when the font is
// missing), 1.3 of its size tall.
Rect Box(const FontAtlas& font, const Text& t) {
  const float w = font.loaded() ? font.Width(t.text, t.size_px) : 0.52f * t.size_px * static_cast<float>(t.text.size());
  return Rect{t.x, t.y, w, 1.3f * t.size_px, {}};
}
bool Overlap(const Rect& a, const Rect& b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}
bool Inside(const Rect& outer, float x, float y) {
  return x >= outer.x && x < outer.x + outer.w && y >= outer.y && y < outer.y + outer.h;
}

// Fails (saying which) if the legend overlaps a text that is not its own, the minimap or
// the vehicle.
void ExpectLegendCoversNothing(const Scene& s, const FontAtlas& font, const Eigen::Vector3d& vehicle_W,
                               const std::string& what) {
  const Rect& L = s.legend_box;
  for (const Text& t : s.texts) {
    if (Inside(L, t.x, t.y)) continue;  // the legend's own
    EXPECT_FALSE(Overlap(L, Box(font, t))) << what << ": the legend covers '" << t.text << "'";
  }
  if (s.minimap.enabled) {
    EXPECT_FALSE(Overlap(L, s.minimap.rect)) << what << ": the legend covers the minimap";
  }
  // Nor the vehicle.
  Eigen::Vector2f v;
  if (ProjectToPixel(s.camera, s.width, s.height, vehicle_W.cast<float>(), &v)) {
    EXPECT_FALSE(Inside(L, v.x(), v.y())) << what << ": the legend covers the vehicle";
  }
  // Its own texts stay inside it.
  for (const Text& t : s.texts) {
    if (!Inside(L, t.x, t.y)) continue;
    const Rect b = Box(font, t);
    EXPECT_LE(b.x + b.w, L.x + L.w + 1) << what << ": '" << t.text << "' runs out of the legend";
  }
}

bool HasText(const Scene& s, const std::string& needle) {
  for (const Text& t : s.texts)
    if (t.text.find(needle) != std::string::npos) return true;
  return false;
}

FontAtlas HudFont() {
  FontAtlas f;
  f.Load(DefaultFontPath());
  return f;
}

TEST(HudLayout, TheLegendNamesWhatIsDrawnAndCoversNoTextNorTheMinimap) {
  const FontAtlas font = HudFont();
  const World w = test::ForestWorld(60);
  for (const auto& [W, H] : {std::pair<int, int>{1280, 720}, {1920, 1080}, {800, 600}, {640, 360}}) {
    const std::string size = std::to_string(W) + "x" + std::to_string(H);
    FrameInput base = StartPose(w);
    base.legend = true;
    base.has_safety = true;
    base.safety_mode = "on";
    base.hud_lines = {"heading 000 deg   goal 30.0 m, bearing 000 deg (0 deg left)", "elapsed 3.1 s of 60 s"};
    SceneOptions so;
    so.width = W;
    so.height = H;
    const float aspect = static_cast<float>(W) / static_cast<float>(H);
    Scene s;

    // Held, a push refused: the banner in the lower third and the stick picture.
    FrameInput held = base;
    held.state = safety::SupervisorState::kHolding;
    held.guidance.phase = safety::Phase::kRefused;
    held.guidance.held_s = 1.2;
    held.guidance.accepted.assign(16, 0);
    held.guidance.accepted[8] = 1;
    held.guidance.last.reason = safety::Refusal::kCStop;
    held.guidance.last.distance = 0.8;
    BuildScene(held, MakeCamera(CameraMode::kFollow, held, aspect), so, &s);
    if (W >= 1280) {
      EXPECT_GT(s.legend_box.w, 0) << size << ": no room for the legend in flight";
    }
    if (s.legend_box.w > 0) ExpectLegendCoversNothing(s, font, base.p_W, size + " held");
    // Everything the view draws is named.
    if (s.legend_box.w > 0) {
      for (const char* name : {"goal", "start", "arena bounds", "disc and heading line", "minimap", "where you hit",
                               "your track", "observed map", "shadow"}) {
        EXPECT_TRUE(HasText(s, name)) << size << ": the legend does not name the " << name;
      }
    }

    // The result screen, centred, and against the right edge (the collision replay).
    for (const float anchor : {0.5f, 1.0f}) {
      FrameInput result = base;
      result.flight_hud = false;
      result.panel.title = "RESULT: collision";
      result.panel.title_scale = 1.6f;
      result.panel.anchor_x = anchor;
      for (int i = 0; i < 12; ++i) result.panel.lines.push_back("  +400  progress, 62 % of the way, and a long line");
      result.collided = true;
      result.collision_W = w.start_W + Eigen::Vector3d(2, 0, 0);
      result.collision_object = "forest#17";
      BuildScene(result, MakeCamera(CameraMode::kFollow, result, aspect), so, &s);
      if (W >= 1280) {
        EXPECT_GT(s.legend_box.w, 0) << size << ": no room for the legend by the result";
      }
      if (s.legend_box.w > 0) ExpectLegendCoversNothing(s, font, base.p_W, size + " result anchored at " + std::to_string(anchor));
    }

    // The top camera: no minimap; the scale bar at the bottom.
    BuildScene(held, MakeCamera(CameraMode::kTop, held, aspect), so, &s);
    if (s.legend_box.w > 0) ExpectLegendCoversNothing(s, font, base.p_W, size + " top");
    if (s.legend_box.w > 0) {
      EXPECT_FALSE(Overlap(s.legend_box, s.scale_bar)) << size;
    }
  }
}

TEST(HudLayout, TheTopCamerasScaleBarIsItsLabelledLength) {
  const World w = test::ForestWorld(60);
  FrameInput in = StartPose(w);
  in.p_W = Eigen::Vector3d(3, -2, 1.5);
  for (const float window : {20.0f, 6.0f, 60.0f, 0.0f}) {
    SceneOptions so;
    so.width = 640;
    so.height = 360;
    const Camera cam = MakeCamera(CameraMode::kTop, in, 640.0f / 360.0f, window);
    Scene s;
    BuildScene(in, cam, so, &s);
    ASSERT_GT(s.scale_bar_m, 0) << window;
    // The label names the length.
    char label[32];
    std::snprintf(label, sizeof label, s.scale_bar_m < 1 ? "%.1f m" : "%.0f m", s.scale_bar_m);
    EXPECT_TRUE(HasText(s, label)) << label;
    // scale_bar_m metres on the ground, through the camera's projection, in pixels.
    Eigen::Vector2f a, b;
    const Eigen::Vector3f p = in.p_W.cast<float>();
    ASSERT_TRUE(ProjectToPixel(cam, 640, 360, p, &a));
    ASSERT_TRUE(ProjectToPixel(cam, 640, 360, p + Eigen::Vector3f(s.scale_bar_m, 0, 0), &b));
    const float want = (b - a).norm();
    EXPECT_NEAR(s.scale_bar.w, want, 1.0f) << label << " at window " << window;
    EXPECT_GT(s.scale_bar.w, 20.0f);
    EXPECT_LE(s.scale_bar.w, 640.0f / 6.0f + 1.0f);

    // And drawn: the white bar's run of pixels along its middle row.
    OffscreenRenderer r(640, 360);
    const std::vector<uint8_t>& rgb = r.Render(s);
    const int row = static_cast<int>(s.scale_bar.y + 0.5f * s.scale_bar.h);
    const int mid = static_cast<int>(s.scale_bar.x + 0.5f * s.scale_bar.w);
    auto white = [&](int x) {
      const uint8_t* q = &rgb[(static_cast<size_t>(row) * 640 + x) * 3];
      return q[0] > 215 && q[1] > 215 && q[2] > 215;
    };
    ASSERT_TRUE(white(mid)) << label;
    int x0 = mid, x1 = mid;
    while (x0 > 0 && white(x0 - 1)) --x0;
    while (x1 < 639 && white(x1 + 1)) ++x1;
    EXPECT_NEAR(static_cast<float>(x1 - x0 + 1), want, 2.0f) << label << " at window " << window;
  }
  // The perspective cameras have no scale bar.
  Scene s;
  SceneOptions so;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, 640.0f / 480.0f), so, &s);
  EXPECT_EQ(s.scale_bar_m, 0);
}

TEST(HudLayout, TheGaugeShowsTheStopsCStopDuringAStop) {
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);
  in.has_safety = true;
  in.safety_mode = "on";
  in.beta = 0.3;
  in.state = safety::SupervisorState::kStopping;
  in.c_stop_at_stop = 0.12;  // the monitor does not judge during the stop: c_stop_min is NaN
  SceneOptions so;
  so.width = 640;
  so.height = 360;
  so.minimap = false;
  Scene s;
  const Camera cam = MakeCamera(CameraMode::kFollow, in, 640.0f / 360.0f);
  BuildScene(in, cam, so, &s);
  EXPECT_TRUE(HasText(s, "C_stop   0.12 at the stop"));
  OffscreenRenderer r(640, 360);
  std::vector<uint8_t> rgb = r.Render(s);
  // The bar's fill, red below beta, at the bottom left (k = 0.5: the bar is 150 x 8 px at
  // (6, 346); 0.12 is a fifth of the way along [-0.5, 2.5]).
  auto red = [&](const std::vector<uint8_t>& img) {
    int n = 0;
    for (int y = 347; y < 353; ++y)
      for (int x = 8; x < 36; ++x) {
        const uint8_t* q = &img[(static_cast<size_t>(y) * 640 + x) * 3];
        n += q[0] > 190 && q[1] < 90 && q[2] < 90;
      }
    return n;
  };
  EXPECT_GT(red(rgb), 100);
  // Without the stop's value (what the gauge drew before): no fill.
  in.c_stop_at_stop = std::numeric_limits<double>::quiet_NaN();
  BuildScene(in, cam, so, &s);
  rgb = r.Render(s);
  EXPECT_EQ(red(rgb), 0);
  EXPECT_TRUE(HasText(s, "C_stop min   --"));
}

TEST(HudLayout, WhileHeldNoVoxelIsDrawnNearTheVehicle) {
  const World w = test::SmallWorld();
  FrameInput in = StartPose(w);
  std::vector<Eigen::Vector3f> voxels;
  const Eigen::Vector3f c = in.p_W.cast<float>();
  for (float x = -2.5f; x <= 2.5f; x += 0.1f)
    for (float z = -1; z <= 1; z += 0.1f) voxels.push_back(c + Eigen::Vector3f(x, 0.6f, z));
  in.voxels_W = &voxels;
  in.voxel_size = 0.1;
  auto near_voxels = [&](safety::SupervisorState st, float r) {
    in.state = st;
    Scene s;
    SceneOptions so;
    BuildScene(in, MakeCamera(CameraMode::kFollow, in, 640.0f / 480.0f), so, &s);
    int n = 0;
    for (const Point& p : s.points)
      if (p.shape == PointShape::kSquare && (p.p_W - c).norm() < r && p.rgba.w() > 0) ++n;
    return n;
  };
  EXPECT_GT(near_voxels(safety::SupervisorState::kMonitoring, 1.5f), 50);  // flying: drawn
  EXPECT_GT(near_voxels(safety::SupervisorState::kStopping, 1.5f), 50);
  EXPECT_EQ(near_voxels(safety::SupervisorState::kHolding, 1.5f), 0);      // held: cleared
  EXPECT_GT(near_voxels(safety::SupervisorState::kHolding, 2.1f), 20);     // farther: still drawn
}

}  // namespace
}  // namespace skystop::render
