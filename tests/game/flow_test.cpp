// A scripted game under SDL_VIDEODRIVER=offscreen (EGL, no X): the flow goes start,
// countdown, flight, finish; the window's frames are not blank; the HUD says what it must;
// the recorded session replays to the same summary; pause freezes the sim.
#include "app/game/game.h"
#include "app/game/input.h"
#include "app/game/session.h"
#include "engine/render/sdl_window.h"
#include "tests/app/cli_util.h"

#include <SDL.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <set>

namespace skystop::game {
namespace {

using skystop_test::TempDir;

// Distinct colours in a frame (a blank or single-colour frame has one or two).
size_t Colours(const std::vector<uint8_t>& rgb) {
  std::set<uint32_t> c;
  for (size_t i = 0; i + 2 < rgb.size(); i += 3 * 7)
    c.insert((uint32_t(rgb[i]) << 16) | (uint32_t(rgb[i + 1]) << 8) | rgb[i + 2]);
  return c.size();
}

bool HudHas(const Game& g, const std::string& s) {
  for (const std::string& l : g.screen_text())
    if (l.find(s) != std::string::npos) return true;
  return false;
}

class Flow : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("SDL_VIDEODRIVER", "offscreen", 1);  // EGL, no X
    try {
      win_ = std::make_unique<render::SdlWindow>("skystop test", 256, 144, render::GlRendererOptions{}, false);
    } catch (const std::runtime_error& e) {
      GTEST_SKIP() << "no SDL GL window here: " << e.what();
    }
  }
  std::unique_ptr<render::SdlWindow> win_;
};

// A game with no countdown that records its sessions under dir.
GameOptions Recorded(const TempDir& dir, int arena, double max_time) {
  GameOptions go;
  go.sessions_root = dir.path() + "/sessions";
  go.countdown = 0;
  go.max_time = max_time;
  go.arena = arena;
  go.stamp = [] { return std::string("20260101-000000"); };
  return go;
}

// From the start screen into the flight (the countdown is 0).
void StartFlying(Game* g) {
  g->Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, 1.0 / 60);
  g->Update(InputFrame{}, 1.0 / 60);
}

TEST_F(Flow, ScriptedSessionGoesStartCountdownFlightFinishAndReplays) {
  TempDir dir;
  // Confirm on the start screen, fly sideways at a warehouse wall at full stick (the
  // safety module has to stop it), let go, fly on along the aisle, pause, and let the trial
  // finish by its time limit.
  const std::string script = dir.Write("script.csv",
                                       "t,input,value\n"
                                       "0.2,menu_down,1\n"   // to the safety row
                                       "0.3,menu_left,1\n"   // on -> off
                                       "0.4,menu_right,1\n"  // back to on
                                       "0.5,confirm,1\n"
                                       "3.6,left,-1\n"     // sideways to the right, at the wall 2.7 m away
                                       "8.5,left,0\n"      // held by the safety module: let go
                                       "9.0,left,1\n"      // and back away: control returned
                                       "9.8,left,0\n"
                                       "10.5,pause,1\n"
                                       "11.0,pause,1\n");
  ScriptInput in(script);
  GameOptions go;
  go.sessions_root = dir.path() + "/sessions";
  go.max_time = 12;
  go.arena = 1;  // warehouse
  go.stamp = [] { return std::string("20260101-000000"); };
  go.started = [] { return std::string("2026-01-01 00:00:00"); };
  Game game(go);
  render::Scene scene;
  std::vector<uint8_t> rgb;
  const double frame = 1.0 / 60;
  double clock = 0;
  bool countdown_digits = false, stop_cue = false, returned_cue = false;
  double t_pause = -1;
  size_t colours_start = 0, colours_flight = 0;
  for (int f = 0; f < 60 * 40 && game.phase() != Phase::kResult; ++f) {
    const InputFrame fr = in.Frame(clock);
    clock += frame;
    game.Update(fr, frame);
    const bool draw = f % 45 == 0;
    if (draw || game.phase() == Phase::kCountdown || (game.trial() && game.trial()->supervisor().state() != safety::SupervisorState::kMonitoring) || f % 10 == 0) {
      game.BuildFrame(256, 144, &scene);
      countdown_digits |= game.phase() == Phase::kCountdown && HudHas(game, "3");
      stop_cue |= HudHas(game, "SAFETY STOP: release the sticks");
      returned_cue |= HudHas(game, "control returned");
      if (draw) {
        win_->Draw(scene, &rgb);
        win_->Swap();
        if (game.phase() == Phase::kStart) colours_start = std::max(colours_start, Colours(rgb));
        if (game.phase() == Phase::kFlight) colours_flight = std::max(colours_flight, Colours(rgb));
      }
    }
    if (game.phase() == Phase::kPaused) {
      if (t_pause < 0) t_pause = game.trial()->t();
      EXPECT_EQ(game.trial()->t(), t_pause);  // paused: the sim does not advance
      EXPECT_EQ(game.last_steps(), 0);
    }
  }
  const std::vector<Phase> want = {Phase::kStart, Phase::kCountdown, Phase::kFlight, Phase::kPaused,
                                   Phase::kFlight, Phase::kResult};
  EXPECT_EQ(game.history(), want);
  EXPECT_TRUE(countdown_digits);
  EXPECT_GT(colours_start, 20u);   // the arena behind the menu, not a blank frame
  EXPECT_GT(colours_flight, 20u);
  ASSERT_NE(game.trial(), nullptr);
  const TrialSummary& s = game.trial()->Summary();
  EXPECT_EQ(s.safety, "on");
  EXPECT_EQ(s.pilot, "player");
  // Full stick at the wall: the safety module steps in, and says so on screen; after the
  // sticks are let go it hands control back, and says that too.
  EXPECT_FALSE(s.collided);
  EXPECT_GE(s.stops.size(), 1u);
  EXPECT_TRUE(stop_cue);
  EXPECT_TRUE(returned_cue);
  game.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(game, "RESULT")) << game.hud().front();
  EXPECT_TRUE(HudHas(game, "SCORE"));
  EXPECT_EQ(Phase::kResult, game.phase());
  std::printf("outcome %s after %.2f s, %zu stops, stop cue %d, returned cue %d\n", s.outcome.c_str(), s.time_s,
              s.stops.size(), stop_cue, returned_cue);

  // Recorded, and the replay gives the same summary.
  ASSERT_EQ(game.sessions().size(), 1u);
  const Session rec = LoadSession(game.sessions()[0], true);
  EXPECT_EQ(rec.info.steps, std::lround(s.time_s / game.trial()->dt()));
  EXPECT_FALSE(rec.info.aborted);
  EXPECT_EQ(rec.info.input, "script");
  const std::unique_ptr<Trial> re = ReplaySession(rec);
  EXPECT_EQ(CompareSummaries(rec.summary_json, SummaryJson(re->Summary(), 2)), "");
  EXPECT_EQ(re->Trajectory().size(), game.trial()->Trajectory().size());
  EXPECT_EQ(re->body().p_W, game.trial()->body().p_W);  // bit for bit

  // Fly again from the result screen: a second session, next to the first.
  game.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, frame);
  EXPECT_EQ(game.phase(), Phase::kCountdown);
  for (int i = 0; i < 200 && game.phase() != Phase::kFlight; ++i) game.Update(InputFrame{}, frame);
  game.Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, frame);  // end it at once
  EXPECT_EQ(game.phase(), Phase::kResult);
  ASSERT_EQ(game.sessions().size(), 2u);
  EXPECT_NE(game.sessions()[0], game.sessions()[1]);
  const Session second = LoadSession(game.sessions()[1], true);
  EXPECT_TRUE(second.info.aborted);
  EXPECT_EQ(CompareSummaries(second.summary_json, SummaryJson(ReplaySession(second)->Summary(), 2)), "");
}

// The safety toggle (F1 / gamepad X) acts in the flight where it is pressed: on -> off
// mid-flight, full stick at a warehouse wall then crashes (it would have been stopped), the
// summary lists the change, the session records it, and the replay toggles at the same step.
TEST(SafetyToggle, ActsMidFlightIsRecordedAndReplays) {
  TempDir dir;
  Game g(Recorded(dir, 1, 15));  // warehouse
  const double frame = 1.0 / 60;
  StartFlying(&g);
  ASSERT_EQ(g.phase(), Phase::kFlight);
  for (int i = 0; i < 60; ++i) g.Update(InputFrame{{}, true, {}, "script", ""}, frame);  // 1 s of hover: map built
  EXPECT_EQ(g.trial()->method(), safety::Method::kOn);
  // on -> brake -> limiter -> off, pressed three times in one frame.
  g.Update(InputFrame{{}, true, {Action::kSafety, Action::kSafety, Action::kSafety}, "script", ""}, frame);
  EXPECT_EQ(g.trial()->method(), safety::Method::kOff);
  render::Scene scene;
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "safety off now"));
  Sticks right{};
  right[Axis::kLeft] = -1;  // full stick sideways at the wall 2.7 m to the right
  for (int i = 0; i < 60 * 8 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{right, true, {}, "script", ""}, frame);
  ASSERT_EQ(g.phase(), Phase::kResult);
  const TrialSummary& s = g.trial()->Summary();
  EXPECT_EQ(s.safety, "on");
  EXPECT_TRUE(s.collided) << "with the safety off, full stick at the wall must crash";
  EXPECT_TRUE(s.stops.empty());
  ASSERT_EQ(s.safety_changes.size(), 1u);
  EXPECT_EQ(s.safety_changes[0].second, "off");
  EXPECT_NEAR(s.safety_changes[0].first, 1.0, 0.05);
  ASSERT_EQ(g.sessions().size(), 1u);
  const Session rec = LoadSession(g.sessions()[0], true);
  ASSERT_EQ(rec.info.safety_changes.size(), 3u);  // every press, at the same step
  EXPECT_EQ(rec.info.safety_changes[2].second, "off");
  EXPECT_EQ(CompareSummaries(rec.summary_json, SummaryJson(ReplaySession(rec)->Summary(), 2)), "");
  EXPECT_NE(rec.summary_json.find("safety_changes"), std::string::npos);
}

// After a collision the result screen offers a rewind: the trial goes back 3 s (its saved
// state restored), waits paused, and flies on; the session recorded is the flight as
// finally flown, which replays to the same summary, with the rewind counted.
TEST(Rewind, AfterACollisionGoesBackThreeSecondsFliesOnAndReplays) {
  TempDir dir;
  GameOptions go = Recorded(dir, 1, 20);  // warehouse
  go.safety = safety::Method::kOff;
  Game g(go);
  const double frame = 1.0 / 60;
  StartFlying(&g);
  ASSERT_EQ(g.phase(), Phase::kFlight);
  for (int i = 0; i < 60 * 2; ++i) g.Update(InputFrame{{}, true, {}, "script", ""}, frame);  // 2 s of hover
  Sticks right{};
  right[Axis::kLeft] = -1;  // full stick sideways at the wall 2.7 m to the right
  for (int i = 0; i < 60 * 8 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{right, true, {}, "script", ""}, frame);
  ASSERT_EQ(g.phase(), Phase::kResult);
  ASSERT_TRUE(g.trial()->Summary().collided);
  const double hit_t = g.trial()->Summary().collision.t;
  ASSERT_GT(hit_t, kRewindSeconds);
  EXPECT_TRUE(g.CanRewind());
  render::Scene scene;
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "rewind 3 s"));
  ASSERT_EQ(g.sessions().size(), 1u);  // the collision itself was recorded

  g.Update(InputFrame{{}, true, {Action::kRewind}, "script", ""}, frame);
  ASSERT_EQ(g.phase(), Phase::kPaused);
  EXPECT_EQ(g.rewinds(), 1);
  EXPECT_FALSE(g.trial()->Done());
  EXPECT_FALSE(g.trial()->Summary().collided);
  EXPECT_LE(g.trial()->t(), hit_t - kRewindSeconds + 1e-9);
  EXPECT_GE(g.trial()->t(), hit_t - kRewindSeconds - kCheckpointPeriod - 0.02);
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "rewound to"));
  // Paused: nothing moves until the player resumes; then hover clear of the wall.
  const double t_rewound = g.trial()->t();
  g.Update(InputFrame{{}, true, {}, "script", ""}, frame);
  EXPECT_EQ(g.trial()->t(), t_rewound);
  g.Update(InputFrame{{}, true, {Action::kPause}, "script", ""}, frame);
  Sticks back{};
  back[Axis::kLeft] = 0.5;  // away from the wall
  for (int i = 0; i < 60 * 4 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{back, true, {}, "script", ""}, frame);
  ASSERT_EQ(g.phase(), Phase::kFlight);
  EXPECT_GT(g.trial()->t(), hit_t);
  EXPECT_FALSE(g.trial()->Summary().collided);
  g.Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, frame);  // end it here
  ASSERT_EQ(g.sessions().size(), 2u);
  const Session rec = LoadSession(g.sessions()[1], true);
  EXPECT_EQ(rec.info.rewinds, 1);
  EXPECT_EQ(static_cast<size_t>(rec.info.steps), rec.inputs.size());
  EXPECT_FALSE(rec.summary_json.find("\"collided\": true") != std::string::npos);
  EXPECT_EQ(CompareSummaries(rec.summary_json, SummaryJson(ReplaySession(rec)->Summary(), 2)), "");
}

// Pressed during a stop, the toggle waits for the stop to end (a stop is never abandoned
// half-way), says so, and then takes over.
TEST(SafetyToggle, DuringAStopWaitsForTheStopToEnd) {
  TempDir dir;
  Game g(Recorded(dir, 1, 20));  // warehouse
  const double frame = 1.0 / 60;
  StartFlying(&g);
  for (int i = 0; i < 60; ++i) g.Update(InputFrame{{}, true, {}, "script", ""}, frame);
  Sticks right{};
  right[Axis::kLeft] = -1;
  int f = 0;
  for (; f < 60 * 8 && g.trial()->supervisor().state() == safety::SupervisorState::kMonitoring; ++f)
    g.Update(InputFrame{right, true, {}, "script", ""}, frame);
  ASSERT_NE(g.trial()->supervisor().state(), safety::SupervisorState::kMonitoring) << "no stop at the wall";
  g.Update(InputFrame{right, true, {Action::kSafety}, "script", ""}, frame);  // on -> brake
  EXPECT_EQ(g.trial()->method(), safety::Method::kOn);
  EXPECT_TRUE(g.trial()->method_pending());
  render::Scene scene;
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "safety brake when this stop ends"));
  EXPECT_TRUE(HudHas(g, "takes over when this stop ends"));
  // Let go, then steer away from the wall: the stop ends, control returns, brake is in force.
  Sticks away{};
  away[Axis::kLeft] = 0.5;
  for (int i = 0; i < 60 * 6 && g.trial()->method_pending(); ++i)
    g.Update(InputFrame{i < 60 ? Sticks{} : away, true, {}, "script", ""}, frame);
  EXPECT_FALSE(g.trial()->method_pending());
  EXPECT_EQ(g.trial()->method(), safety::Method::kBrake);
  ASSERT_EQ(g.trial()->Summary().safety_changes.size(), 1u);
  EXPECT_EQ(g.trial()->Summary().safety_changes[0].second, "brake");
  EXPECT_FALSE(g.trial()->Summary().collided);
}

// The start screen's forest density thins or thickens the forest the flight is flown in; the
// session records it and the replay flies the same forest.
TEST(StartScreen, ForestDensityChangesTheForestAndReplays) {
  TempDir dir;
  Game g(Recorded(dir, 0, 3));  // forest
  const double frame = 1.0 / 60;
  render::Scene scene;
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "density    x1.00  (120 trunks)")) << g.hud()[4];
  // Down three rows to the density, two steps left: x0.50.
  g.Update(InputFrame{{}, true, {Action::kMenuDown, Action::kMenuDown, Action::kMenuDown, Action::kMenuLeft,
                                 Action::kMenuLeft}, "script", ""}, frame);
  g.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(g, "density    x0.50  (60 trunks)")) << g.hud()[4];
  StartFlying(&g);
  ASSERT_EQ(g.phase(), Phase::kFlight);
  EXPECT_EQ(g.trial()->world().obstacles.size(), 60u);
  Sticks fwd{};
  fwd[Axis::kForward] = 1;
  for (int i = 0; i < 60 * 4 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{fwd, true, {}, "script", ""}, frame);
  ASSERT_EQ(g.sessions().size(), 1u);
  const Session rec = LoadSession(g.sessions()[0], true);
  EXPECT_EQ(rec.info.forest_density, 0.5);
  const std::unique_ptr<Trial> re = ReplaySession(rec);
  EXPECT_EQ(re->world().obstacles.size(), 60u);
  EXPECT_EQ(CompareSummaries(rec.summary_json, SummaryJson(re->Summary(), 2)), "");
  // The warehouse has no forest: the row says so and the setting does not apply.
  GameOptions gw;
  gw.arena = 1;
  Game w(gw);
  w.BuildFrame(256, 144, &scene);
  EXPECT_TRUE(HudHas(w, "no forest in this arena"));
}

TEST(Steps, FixedStepsFollowTheFrameTimeNotTheFrameCount) {
  // The same 2 s of flight at 30, 60 and 144 frames per second take the same number of
  // physics steps (+-1), and a long stall is capped.
  for (double fps : {30.0, 60.0, 144.0}) {
    GameOptions go;
    go.countdown = 0;
    Game g(go);
    g.Update(InputFrame{{}, true, {Action::kConfirm}, "t", ""}, 1 / fps);
    g.Update(InputFrame{}, 1 / fps);
    ASSERT_EQ(g.phase(), Phase::kFlight);
    const int frames = static_cast<int>(std::lround(2.0 * fps));
    for (int i = 0; i < frames; ++i) g.Update(InputFrame{}, 1 / fps);
    EXPECT_NEAR(g.trial()->t(), 2.0, 0.0041) << fps;
    g.Update(InputFrame{}, 5.0);  // a 5 s stall
    EXPECT_EQ(g.last_steps(), go.max_steps_per_frame);
  }
}

// The screens: the start screen shows the arena, mode, density, max speed, the goal's
// distance and the personal best in this arena and mode (from the recorded flights); the
// countdown is one large digit in the middle of the picture; the result replaces the HUD.
TEST(Screens, StartShowsGoalAndPersonalBestCountdownIsLargeAndCentred) {
  TempDir dir;
  GameOptions go = Recorded(dir, 1, 8);  // warehouse
  go.countdown = 3;
  Game g(go);
  render::Scene scene;
  g.BuildFrame(640, 360, &scene);
  EXPECT_TRUE(HudHas(g, "goal       44 m from the start"));
  EXPECT_TRUE(HudHas(g, "your best  -- (no flight yet in this arena with safety on)"));
  EXPECT_TRUE(HudHas(g, "max speed  2.0 m/s"));
  EXPECT_TRUE(HudHas(g, "density"));
  EXPECT_FALSE(HudHas(g, "elapsed"));
  // Countdown: the digit is the largest text, centred.
  g.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, 1.0 / 60);
  ASSERT_EQ(g.phase(), Phase::kCountdown);
  g.BuildFrame(640, 360, &scene);
  const render::Text* digit = nullptr;
  float others = 0;
  for (const render::Text& t : scene.texts) {
    if (t.text == "3") digit = &t;
    else others = std::max(others, t.size_px);
  }
  ASSERT_NE(digit, nullptr);
  EXPECT_GT(digit->size_px, 3 * others);
  EXPECT_NEAR(digit->x + 0.26f * digit->size_px, 320, 40);  // its middle at the picture's
  EXPECT_GT(digit->y, 60);
  EXPECT_LT(digit->y + digit->size_px, 300);
  // Fly it out (8 s hover: a timeout, flown to its end), and back on the start screen the
  // personal best is this flight's score.
  for (int i = 0; i < 60 * 12 && g.phase() != Phase::kResult; ++i) g.Update(InputFrame{}, 1.0 / 60);
  ASSERT_EQ(g.phase(), Phase::kResult);
  const long score = g.score().total;
  EXPECT_GE(score, 1);
  g.Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, 1.0 / 60);
  ASSERT_EQ(g.phase(), Phase::kStart);
  g.BuildFrame(640, 360, &scene);
  EXPECT_TRUE(HudHas(g, "your best  score " + std::to_string(score) + ", no goal reached yet (safety on)"));
  // Another mode has no best yet: the menu's safety row changes what is shown.
  g.Update(InputFrame{{}, true, {Action::kMenuDown, Action::kMenuRight}, "script", ""}, 1.0 / 60);
  g.BuildFrame(640, 360, &scene);
  EXPECT_TRUE(HudHas(g, "your best  -- (no flight yet in this arena with safety brake)"));
}

TEST(ScoreFormula, RewardsTheGoalProgressAndSpeedPunishesCollisionsAndStops) {
  TrialSummary s;
  s.outcome = "success";
  s.time_s = 40;
  s.mean_speed_mps = 1.5;
  const ScoreCard c = ScoreFlight(s, 120, 1.0, false);
  EXPECT_EQ(c.total, 1000 + 5 * 80 + 400 + 150);
  long sum = 0;
  for (const auto& t : c.terms) sum += t.points;
  EXPECT_EQ(sum, c.total);  // the breakdown adds up to the score
  TrialSummary faster = s;
  faster.time_s = 30;
  faster.mean_speed_mps = 2.0;
  EXPECT_GT(ScoreFlight(faster, 120, 1.0, false).total, c.total);
  TrialSummary stopped = s;
  stopped.stops.resize(2);
  EXPECT_EQ(ScoreFlight(stopped, 120, 1.0, false).total, c.total - 50);
  TrialSummary crashed = s;
  crashed.outcome = "collision";
  crashed.collided = true;
  EXPECT_LT(ScoreFlight(crashed, 120, 0.5, false).total, c.total);
  // Quitting never scores; a flight flown to its end always does, however badly.
  TrialSummary quick = s;
  quick.outcome = "timeout";
  quick.time_s = 12;
  quick.mean_speed_mps = 2.0;
  EXPECT_EQ(ScoreFlight(quick, 120, 0.3, true).total, 0);
  TrialSummary held = s;
  held.outcome = "timeout";
  held.time_s = 120;
  held.mean_speed_mps = 0.2;
  held.stops.resize(40);
  EXPECT_GE(ScoreFlight(held, 120, 0.1, false).total, 1);
  // A timeout that got further outscores one that did not.
  held.stops.resize(4);
  EXPECT_GT(ScoreFlight(held, 120, 0.9, false).total, ScoreFlight(held, 120, 0.2, false).total);
}

// Through the game: Esc after a few seconds of good flying scores less than a flight flown
// to its time limit; the result screen replaces the flight HUD with the breakdown, and the
// session records the score.
TEST(ScoreInTheGame, AQuitFlightScoresLessThanAFlownOneAndTheResultShowsTheBreakdown) {
  TempDir dir;
  auto fly = [&](bool quit) {
    Game g(Recorded(dir, 1, 15));  // warehouse, 15 s
    StartFlying(&g);
    Sticks fwd{};
    fwd[Axis::kForward] = 1;
    for (int i = 0; i < 60 * 4 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{fwd, true, {}, "script", ""}, 1.0 / 60);
    if (quit) g.Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, 1.0 / 60);
    for (int i = 0; i < 60 * 20 && g.phase() == Phase::kFlight; ++i) g.Update(InputFrame{}, 1.0 / 60);
    EXPECT_EQ(g.phase(), Phase::kResult);
    render::Scene scene;
    g.BuildFrame(640, 360, &scene);
    EXPECT_TRUE(HudHas(g, "SCORE"));
    EXPECT_FALSE(HudHas(g, "elapsed")) << "the result screen replaces the flight HUD";
    EXPECT_FALSE(HudHas(g, "speed  ")) << "no flight HUD line under the result";
    if (quit) EXPECT_TRUE(HudHas(g, "quit: no score"));
    else EXPECT_TRUE(HudHas(g, "progress, "));
    EXPECT_EQ(LoadSession(g.sessions().back(), false).info.score, g.score().total);
    return g.score().total;
  };
  const long quit = fly(true), flown = fly(false);
  EXPECT_EQ(quit, 0);
  EXPECT_GT(flown, quit);
}

}  // namespace
}  // namespace skystop::game
