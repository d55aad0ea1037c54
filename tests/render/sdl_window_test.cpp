// The SDL2 window path, lightly: it opens under SDL_VIDEODRIVER=offscreen (EGL, no X), draws
// the same picture as the OSMesa path, and survives switching contexts back and forth.
#include "engine/render/offscreen.h"
#include "engine/render/scene_builder.h"
#include "engine/render/sdl_window.h"
#include "tests/render/test_worlds.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace skystop::render {
namespace {

double MeanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += std::abs(int(a[i]) - int(b[i]));
  return s / static_cast<double>(a.size());
}

TEST(SdlWindow, DrawsWhatTheOffscreenRendererDraws) {
  ::setenv("SDL_VIDEODRIVER", "offscreen", 0);
  std::unique_ptr<SdlWindow> win;
  try {
    win = std::make_unique<SdlWindow>("skystop test", 320, 240, GlRendererOptions{}, false);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "no SDL GL window here: " << e.what();
  }
  int w = 0, h = 0;
  win->Size(&w, &h);
  ASSERT_GT(w, 0);
  ASSERT_GT(h, 0);
  const World world = test::SmallWorld();
  const FrameInput in = StartPose(world);
  SceneOptions so;
  so.width = w;
  so.height = h;
  Scene s;
  BuildScene(in, MakeCamera(CameraMode::kFollow, in, static_cast<float>(w) / h), so, &s);

  OffscreenRenderer off(w, h);
  const std::vector<uint8_t> a = off.Render(s);  // OSMesa current
  std::vector<uint8_t> b;
  win->Draw(s, &b);  // back to the window's context
  win->Swap();
  const std::vector<uint8_t> c = off.Render(s);  // and back again
  ASSERT_EQ(a.size(), b.size());
  EXPECT_LT(MeanAbsDiff(a, b), 1.0);
  EXPECT_TRUE(a == c);
}

}  // namespace
}  // namespace skystop::render
