// The game's picture through the real game loop (Game::Update, BuildFrame): during a real
// stop and the hold after it the C_stop gauge shows the stop's C_stop (it was blank), the
// observed map clears around the held vehicle, and the help names the mute key; a replay's
// HUD names the person who flew a session ("operator NAME"), not "pilot player".
#include "app/game/game.h"
#include "app/game/session.h"
#include "app/trial_frame.h"
#include "tests/app/cli_util.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skystop::game {
namespace {

constexpr double kFrame = 1.0 / 60;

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

// Voxel sprites of the scene within r of p.
int VoxelsNear(const render::Scene& s, const Eigen::Vector3d& p, float r) {
  int n = 0;
  for (const render::Point& q : s.points)
    if (q.shape == render::PointShape::kSquare && (q.p_W - p.cast<float>()).norm() < r) ++n;
  return n;
}

TEST(Picture, TheGaugeShowsCStopDuringTheStopAndTheMapClearsAroundTheHeldVehicle) {
  GameOptions go;
  go.countdown = 0;
  go.max_time = 40;
  go.arena = 1;  // warehouse: a wall 2.7 m to the right
  Game g(go);
  render::Scene scene;
  g.BuildFrame(640, 360, &scene);
  EXPECT_TRUE(ScreenHas(g, "M mute")) << Screen(g);  // the start screen's help names the key
  g.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, kFrame);
  g.Update(InputFrame{}, kFrame);
  Sticks right{};
  right[Axis::kLeft] = -1;
  auto phase = [&] { return g.trial()->supervisor().phase(); };
  // The observed map's cells (above the floor, as the game draws them) within r of p.
  auto mapped_near = [&](const Eigen::Vector3d& p, float r) {
    int n = 0;
    for (const Eigen::Vector3f& v : g.trial()->map().OccupiedCentres())
      n += v.z() > 0.25f && (v - p.cast<float>()).norm() < r;
    return n;
  };
  bool at_stop_seen = false, held_seen = false;
  int stopping_frames = 0;
  for (int i = 0; i < 60 * 12 && g.phase() == Phase::kFlight && !held_seen; ++i) {
    g.Update(InputFrame{i < 60 ? Sticks{} : right, true, {}, "script", ""}, kFrame);
    g.BuildFrame(640, 360, &scene);
    const Eigen::Vector3d p = g.trial()->body().p_W;
    if (phase() == safety::Phase::kStopping) {
      // Never blank during the stop: the monitor's value of the step that triggered it, then
      // the stop's own.
      ++stopping_frames;
      EXPECT_FALSE(ScreenHas(g, "C_stop min   --")) << Screen(g);
      const double c = g.trial()->Summary().stops.back().record.c_stop;
      char want[64];
      std::snprintf(want, sizeof want, "C_stop %6.2f at the stop", c);
      at_stop_seen |= ScreenHas(g, want);
    }
    if (g.trial()->supervisor().state() == safety::SupervisorState::kHolding) {
      held_seen = true;
      EXPECT_TRUE(ScreenHas(g, "at the stop")) << Screen(g);
      // Held beside the wall: the map has cells within 1.5 m of the vehicle; none of them
      // is drawn, those beyond still are.
      std::printf("held %.2f m from the wall: mapped cells within 1 / 1.5 m: %d / %d\n",
                  g.trial()->Summary().min_obstacle_distance_m, mapped_near(p, 1.0f), mapped_near(p, 1.5f));
      EXPECT_GT(mapped_near(p, 1.5f), 20);
      EXPECT_EQ(VoxelsNear(scene, p, 1.5f), 0);
      EXPECT_GT(VoxelsNear(scene, p, 3.0f), 10);
    }
  }
  EXPECT_GT(stopping_frames, 3);
  EXPECT_TRUE(at_stop_seen);
  EXPECT_TRUE(held_seen);
}

TEST(Picture, AReplaysHudNamesTheOperatorWhoFlewIt) {
  skystop_test::TempDir dir;
  GameOptions go;
  go.countdown = 0;
  go.max_time = 2;
  go.arena = 1;
  go.operator_name = "trainee";
  go.sessions_root = dir.path() + "/sessions";
  go.stamp = [] { return std::string("20260101-000000"); };
  Game g(go);
  g.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, kFrame);
  for (int i = 0; i < 60 * 3 && g.phase() != Phase::kResult; ++i) g.Update(InputFrame{}, kFrame);
  ASSERT_EQ(g.sessions().size(), 1u);
  const Session s = LoadSession(g.sessions()[0], true);
  const std::unique_ptr<Trial> re = ReplaySession(s);
  EXPECT_EQ(re->Summary().pilot, "player");
  EXPECT_EQ(app::FlownBy(re->Summary().pilot, s.info.operator_name), "operator trainee");
  // A model pilot's video keeps saying which model flew.
  EXPECT_EQ(app::FlownBy("operator", ""), "pilot operator");
  EXPECT_EQ(app::FlownBy("timeline", "trainee"), "pilot timeline");
}

}  // namespace
}  // namespace skystop::game
