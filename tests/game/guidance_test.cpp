// The trainee's guidance, through the real game loop (Game::Update with synthesised sticks,
// BuildFrame, frames rendered offscreen by OSMesa): what the HUD says during a stop, while
// held (and why a push is refused), at hand-back and with the safety off; the stick picture
// of accepted pushes; the escape candidates gone once control is returned; the legend.
#include "app/game/game.h"
#include "app/trial_frame.h"
#include "engine/render/offscreen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace skystop::game {
namespace {

bool ScreenHas(const Game& g, const std::string& s) {
  for (const std::string& l : g.screen_text())
    if (l.find(s) != std::string::npos) return true;
  return false;
}

std::string Screen(const Game& g) {
  std::string all;
  for (const std::string& l : g.screen_text()) all += l + " | ";
  return all;
}

// Pixels in the rectangle [x0, x1) x [y0, y1) close to (r, g, b).
int PixelsNear(const std::vector<uint8_t>& rgb, int w, int x0, int y0, int x1, int y1, int r, int g, int b) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const uint8_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      if (std::abs(p[0] - r) < 40 && std::abs(p[1] - g) < 40 && std::abs(p[2] - b) < 40) ++n;
    }
  return n;
}

// A point of the scene at q (the scene keeps the supervisor's positions as floats).
bool SceneHasPointAt(const render::Scene& s, const Eigen::Vector3d& q) {
  const Eigen::Vector3f f = q.cast<float>();
  for (const render::Point& p : s.points)
    if ((p.p_W - f).norm() < 1e-6f) return true;
  return false;
}

GameOptions Warehouse(safety::Method safety) {
  GameOptions go;
  go.countdown = 0;
  go.max_time = 40;
  go.arena = 1;  // warehouse: a wall 2.7 m to the right of the start
  go.safety = safety;
  return go;
}

constexpr double kFrame = 1.0 / 60;
constexpr int kW = 640, kH = 360;

struct Driver {
  Game game;
  render::Scene scene;
  explicit Driver(GameOptions go) : game(std::move(go)) {
    game.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, kFrame);
    game.Update(InputFrame{}, kFrame);
  }
  safety::Phase phase() const { return game.trial()->supervisor().phase(); }
  // Flies frames with the sticks s until done() or n frames; builds the frame after each.
  template <class Done>
  bool Fly(const Sticks& s, int n, Done done) {
    for (int i = 0; i < n && game.phase() == Phase::kFlight; ++i) {
      game.Update(InputFrame{s, true, {}, "script", ""}, kFrame);
      game.BuildFrame(kW, kH, &scene);
      if (done()) return true;
    }
    return false;
  }
};

Sticks Side(double left) {
  Sticks s{};
  s[Axis::kLeft] = left;
  return s;
}

TEST(Guidance, StopHoldRefusalAndHandBackAreSaidAndDrawn) {
  Driver d(Warehouse(safety::Method::kOn));
  ASSERT_EQ(d.game.phase(), Phase::kFlight);
  ASSERT_FALSE(d.Fly(Sticks{}, 60, [] { return false; }));  // 1 s of hover: the map is built
  // Full stick at the wall on the right, and keep pushing through the stop.
  ASSERT_TRUE(d.Fly(Side(-1), 60 * 8, [&] { return d.phase() == safety::Phase::kStopping; }));
  EXPECT_TRUE(ScreenHas(d.game, "SAFETY STOP: release the sticks")) << Screen(d.game);
  // While the stop runs its candidates are drawn (they fade within a second).
  const safety::Diagnostics& diag = d.game.trial()->supervisor().diagnostics();
  ASSERT_FALSE(diag.sampled_W.empty());
  bool candidates_drawn = false;
  for (const auto& q : diag.sampled_W) candidates_drawn |= SceneHasPointAt(d.scene, q);
  EXPECT_TRUE(candidates_drawn);

  // Still pushing once it holds: told to let go first.
  ASSERT_TRUE(d.Fly(Side(-1), 60 * 4, [&] { return d.phase() == safety::Phase::kAwaitNeutral; }));
  EXPECT_TRUE(ScreenHas(d.game, "release the sticks")) << Screen(d.game);
  EXPECT_TRUE(ScreenHas(d.game, "HELD")) << Screen(d.game);

  // Sticks centred: the accepted pushes, in words and as a picture.
  ASSERT_TRUE(d.Fly(Sticks{}, 30, [&] { return d.phase() == safety::Phase::kNeutralHold; }));
  d.Fly(Sticks{}, 30, [] { return false; });
  ASSERT_EQ(d.phase(), safety::Phase::kNeutralHold);
  EXPECT_TRUE(ScreenHas(d.game, "push toward a green arrow")) << Screen(d.game);
  EXPECT_TRUE(ScreenHas(d.game, "accepted: ")) << Screen(d.game);
  EXPECT_TRUE(ScreenHas(d.game, "left")) << Screen(d.game);  // away from the wall on the right
  const render::Guidance g = app::TrialGuidance(*d.game.trial());
  ASSERT_EQ(g.accepted.size(), static_cast<size_t>(app::kGuidanceSectors));
  // The sector of the vehicle's right (into the wall) is refused, its left accepted.
  auto sector = [&](double a) {
    const double u = std::remainder(a, 2 * M_PI);
    return static_cast<size_t>(std::lround((u < 0 ? u + 2 * M_PI : u) / (2 * M_PI / app::kGuidanceSectors))) %
           app::kGuidanceSectors;
  };
  EXPECT_EQ(g.accepted[sector(g.yaw - M_PI / 2)], 0);
  EXPECT_EQ(g.accepted[sector(g.yaw + M_PI / 2)], 1);
  EXPECT_GT(g.held_s, 0.4);
  EXPECT_TRUE(ScreenHas(d.game, "stick: push green"));
  render::OffscreenRenderer r(kW, kH);
  const std::vector<uint8_t> held = r.Render(d.scene);
  // The stick picture at the bottom right: green spokes (palette kAccept, unlit rectangles).
  const int green_held = PixelsNear(held, kW, kW - 170, kH - 190, kW, kH, 51, 255, 89);
  EXPECT_GT(green_held, 40);

  // Push into the wall again: refused, and why.
  ASSERT_TRUE(d.Fly(Side(-1), 30, [&] { return d.phase() == safety::Phase::kRefused; }));
  EXPECT_TRUE(ScreenHas(d.game, "REFUSED")) << Screen(d.game);
  EXPECT_TRUE(ScreenHas(d.game, "obstacle")) << Screen(d.game);
  EXPECT_NE(d.game.trial()->supervisor().LastHandBack().reason, safety::Refusal::kNone);
  EXPECT_EQ(d.game.trial()->supervisor().state(), safety::SupervisorState::kHolding);

  // Push away from it: control returned, said for a while; no candidates, no arrows.
  ASSERT_TRUE(d.Fly(Side(1), 60, [&] { return d.phase() == safety::Phase::kFree; }));
  EXPECT_TRUE(ScreenHas(d.game, "control returned")) << Screen(d.game);
  d.Fly(Side(0.5), 20, [] { return false; });
  EXPECT_TRUE(ScreenHas(d.game, "control returned")) << Screen(d.game);
  for (const auto& q : diag.sampled_W) EXPECT_FALSE(SceneHasPointAt(d.scene, q));
  for (const auto& q : diag.grid_W) EXPECT_FALSE(SceneHasPointAt(d.scene, q));
  const std::vector<uint8_t> after = r.Render(d.scene);
  EXPECT_LT(PixelsNear(after, kW, kW - 170, kH - 190, kW, kH, 51, 255, 89), green_held / 10);
  EXPECT_FALSE(ScreenHas(d.game, "stick: push green"));
  EXPECT_FALSE(d.game.trial()->Summary().collided);
}

TEST(Guidance, SafetyOffStaysVisibleThroughTheFlight) {
  Driver d(Warehouse(safety::Method::kOff));
  int frames = 0, said = 0;
  d.Fly(Sticks{}, 30, [&] {
    ++frames;
    said += ScreenHas(d.game, "SAFETY OFF");
    return false;
  });
  EXPECT_EQ(said, frames);
  render::OffscreenRenderer r(kW, kH);
  const std::vector<uint8_t> rgb = r.Render(d.scene);
  // The red tag at the top centre.
  EXPECT_GT(PixelsNear(rgb, kW, kW / 2 - 80, 0, kW / 2 + 80, 50, 140, 13, 13), 200);
  // Switched on mid-flight: the tag goes.
  d.game.Update(InputFrame{{}, true, {Action::kSafety}, "script", ""}, kFrame);
  d.game.BuildFrame(kW, kH, &d.scene);
  EXPECT_FALSE(ScreenHas(d.game, "SAFETY OFF")) << Screen(d.game);
}

TEST(Guidance, LegendTogglesWithItsKeyAndStartsWithTheOption) {
  GameOptions go = Warehouse(safety::Method::kOn);
  Driver d(go);
  d.game.BuildFrame(kW, kH, &d.scene);
  EXPECT_FALSE(ScreenHas(d.game, "LEGEND"));
  d.game.Update(InputFrame{{}, true, {Action::kLegend}, "script", ""}, kFrame);
  d.game.BuildFrame(kW, kH, &d.scene);
  EXPECT_TRUE(ScreenHas(d.game, "LEGEND"));
  EXPECT_TRUE(ScreenHas(d.game, "escape point"));
  EXPECT_TRUE(ScreenHas(d.game, "returns control"));
  d.game.Update(InputFrame{{}, true, {Action::kLegend}, "script", ""}, kFrame);
  d.game.BuildFrame(kW, kH, &d.scene);
  EXPECT_FALSE(ScreenHas(d.game, "LEGEND"));
  go.legend = true;
  Driver e(go);
  e.game.BuildFrame(kW, kH, &e.scene);
  EXPECT_TRUE(ScreenHas(e.game, "LEGEND"));
}

// A collision (safety off, full stick at the wall): the result screen names what was hit
// beside a red mark at the contact point and replays the last two seconds on a loop from a
// camera that sees it, the result panel moved aside.
TEST(Guidance, CollisionIsMarkedNamedAndReplayedFromACameraThatSeesIt) {
  Driver d(Warehouse(safety::Method::kOff));
  d.Fly(Sticks{}, 30, [] { return false; });
  for (int i = 0; i < 60 * 10 && d.game.phase() == Phase::kFlight; ++i)
    d.game.Update(InputFrame{Side(-1), true, {}, "script", ""}, kFrame);
  ASSERT_EQ(d.game.phase(), Phase::kResult);
  const TrialSummary& s = d.game.trial()->Summary();
  ASSERT_TRUE(s.collided);
  d.game.BuildFrame(kW, kH, &d.scene);
  EXPECT_TRUE(ScreenHas(d.game, "HIT: " + s.collision.object)) << Screen(d.game);
  EXPECT_FALSE(ScreenHas(d.game, "out of view")) << Screen(d.game);
  EXPECT_TRUE(ScreenHas(d.game, "replayed from a camera that sees it")) << Screen(d.game);
  // The replay runs through the last two seconds and loops.
  std::vector<double> ts;
  for (int f = 0; f < 60 * 3; ++f) {
    d.game.Update(InputFrame{}, kFrame);
    d.game.BuildFrame(kW, kH, &d.scene);
    ts.push_back(d.game.replay_t());
  }
  ASSERT_TRUE(std::isfinite(ts.front()));
  const auto [lo, hi] = std::minmax_element(ts.begin(), ts.end());
  EXPECT_NEAR(*hi, s.collision.t, 0.02);
  EXPECT_NEAR(*lo, s.collision.t - kCollisionReplaySeconds, 0.1);
  EXPECT_TRUE(std::is_sorted(ts.begin(), ts.begin() + 60));
  EXPECT_FALSE(std::is_sorted(ts.begin(), ts.end())) << "the replay loops";
  // The contact point is in the left part of the view and nothing stands between it and the
  // camera: the mark's red is there in the rendered frame.
  Eigen::Vector2f px;
  ASSERT_TRUE(render::ProjectToPixel(d.scene.camera, kW, kH, s.collision.p_W.cast<float>(), &px));
  EXPECT_GT(px.x(), 0.1f * kW);
  EXPECT_LT(px.x(), 0.5f * kW);
  EXPECT_GT(px.y(), 0.1f * kH);
  EXPECT_LT(px.y(), 0.9f * kH);
  const Eigen::Vector3d eye = d.scene.camera.eye.cast<double>();
  const Eigen::Vector3d to = s.collision.p_W - eye;
  for (const Obstacle& o : d.game.trial()->world().obstacles) {
    double t;
    EXPECT_FALSE(o.Raycast(eye, to.normalized(), to.norm() - 0.2, &t)) << o.name << " hides the contact";
  }
  render::OffscreenRenderer r(kW, kH);
  const std::vector<uint8_t> rgb = r.Render(d.scene);
  const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
  EXPECT_GT(PixelsNear(rgb, kW, std::max(0, x - 30), std::max(0, y - 30), std::min(kW, x + 30), std::min(kH, y + 30), 255,
                       31, 26),
            20);
}

// Asking for the guidance changes nothing in the trial: a flight whose every frame asks is
// the same flight as one that never does.
TEST(Guidance, AskingChangesNothing) {
  auto fly = [](bool ask) {
    Driver d(Warehouse(safety::Method::kOn));
    for (int i = 0; i < 60 * 6 && d.game.phase() == Phase::kFlight; ++i) {
      d.game.Update(InputFrame{Side(i < 60 ? 0.0 : i < 240 ? -1.0 : 0.0), true, {}, "script", ""}, kFrame);
      if (ask) d.game.BuildFrame(kW, kH, &d.scene);
    }
    return SummaryJson(d.game.trial()->Summary(), 2);
  };
  EXPECT_EQ(fly(true), fly(false));
}

}  // namespace
}  // namespace skystop::game
