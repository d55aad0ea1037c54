// The first-flight tutorial (app/game/tutorial.cpp): through real keyboard events (SDL's
// event queue, as the keyboard tests drive it), each step advances only when the trainee does
// the thing, the texts say what to do, it is remembered per operator and not shown again,
// and K, Esc and --no-tutorial skip it. The play command's flags through the binary.
#include "app/game/game.h"
#include "app/game/input.h"
#include "app/game/session.h"
#include "engine/errors.h"
#include "tests/app/cli_util.h"

#include <SDL.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace skystop::game {
namespace {

using skystop_test::Slurp;
using skystop_test::TempDir;
namespace fs = std::filesystem;

constexpr double kFrame = 1.0 / 60;

bool OnScreen(Game* g, const std::string& s) {
  render::Scene scene;
  g->BuildFrame(640, 360, &scene);
  for (const std::string& l : g->screen_text())
    if (l.find(s) != std::string::npos) return true;
  return false;
}

class Tutorial : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SDL_Init(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS), 0) << SDL_GetError();
    dev_ = std::make_unique<DeviceInput>(DefaultGamepadConfig(), InputMode::kKeyboard);
  }
  void TearDown() override {
    dev_.reset();
    SDL_Quit();
  }
  // A key through SDL's event queue, as the window's loop sees it.
  void Key(SDL_Scancode sc, bool down) {
    SDL_Event e{};
    e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
    e.key.keysym.scancode = sc;
    ASSERT_EQ(SDL_PushEvent(&e), 1) << SDL_GetError();
  }
  void Frame(Game* g) {
    SDL_Event e;
    while (SDL_PollEvent(&e)) dev_->HandleEvent(e);
    g->Update(dev_->Sample(), kFrame);
  }
  void Press(SDL_Scancode sc, Game* g) {
    Key(sc, true);
    Frame(g);
    Key(sc, false);
    Frame(g);
  }
  /// Frames until the step changes (at most `seconds`).
  void Until(Game* g, TutorialStep leave, double seconds) {
    for (int i = 0; i < static_cast<int>(seconds / kFrame) && g->tutorial_step() == leave; ++i) Frame(g);
  }
  GameOptions Options(const std::string& op) const {
    GameOptions go;
    go.sessions_root = dir_.path() + "/sessions";
    go.operator_name = op;
    go.tutorial = GameOptions::Tutorial::kAuto;
    go.countdown = 0;
    go.started = [] { return std::string("2026-01-01 00:00:00"); };
    return go;
  }
  TempDir dir_;
  std::unique_ptr<DeviceInput> dev_;
};

TEST_F(Tutorial, EachStepAdvancesOnWhatTheTraineeDoesAndItIsNotShownAgain) {
  Game g(Options("bo"));
  ASSERT_EQ(g.phase(), Phase::kTutorial);
  EXPECT_EQ(g.tutorial_step(), TutorialStep::kWelcome);
  EXPECT_TRUE(OnScreen(&g, "FIRST FLIGHT"));
  EXPECT_TRUE(OnScreen(&g, "K or Esc/B: skip the tutorial"));
  Press(SDL_SCANCODE_RETURN, &g);
  ASSERT_EQ(g.tutorial_step(), TutorialStep::kApproach);
  ASSERT_NE(g.trial(), nullptr);
  EXPECT_EQ(g.trial()->world().name, "tutorial");
  EXPECT_EQ(g.trial()->method(), safety::Method::kOn);
  EXPECT_TRUE(OnScreen(&g, "TUTORIAL 1/4: fly forward at the wall"));
  // Hovering does nothing: the step waits for the trainee.
  for (int i = 0; i < 60; ++i) Frame(&g);
  EXPECT_EQ(g.tutorial_step(), TutorialStep::kApproach);
  // W: forward at the wall until the net stops the vehicle.
  Key(SDL_SCANCODE_W, true);
  Until(&g, TutorialStep::kApproach, 10);
  ASSERT_EQ(g.tutorial_step(), TutorialStep::kLetGo) << "no stop at the wall";
  EXPECT_EQ(g.debrief().stops.size(), 1u);
  EXPECT_TRUE(OnScreen(&g, "TUTORIAL 2/4: stopped. Let go of the sticks"));
  // Still pushing: held, and the step waits for the sticks to be let go.
  for (int i = 0; i < 90; ++i) Frame(&g);
  EXPECT_EQ(g.tutorial_step(), TutorialStep::kLetGo);
  Key(SDL_SCANCODE_W, false);
  Until(&g, TutorialStep::kLetGo, 3);
  ASSERT_EQ(g.tutorial_step(), TutorialStep::kPush);
  EXPECT_TRUE(OnScreen(&g, "TUTORIAL 3/4: sticks centred. Push where an arrow is green"));
  // At the wall again: refused, the step stays and says why.
  Key(SDL_SCANCODE_W, true);
  for (int i = 0; i < 30; ++i) Frame(&g);
  EXPECT_EQ(g.tutorial_step(), TutorialStep::kPush);
  EXPECT_TRUE(OnScreen(&g, "that push was refused: 1 refused:"));
  Key(SDL_SCANCODE_W, false);
  for (int i = 0; i < 10; ++i) Frame(&g);
  // S: back, away from the wall: accepted, control returned.
  Key(SDL_SCANCODE_S, true);
  Until(&g, TutorialStep::kPush, 3);
  ASSERT_EQ(g.tutorial_step(), TutorialStep::kReturned);
  EXPECT_TRUE(std::isfinite(g.debrief().stops[0].time_to_accepted_push_s));
  EXPECT_TRUE(OnScreen(&g, "TUTORIAL 4/4: control returned"));
  Key(SDL_SCANCODE_S, false);
  Press(SDL_SCANCODE_RETURN, &g);
  EXPECT_EQ(g.phase(), Phase::kStart);
  EXPECT_EQ(g.tutorial_step(), TutorialStep::kDone);
  EXPECT_TRUE(OnScreen(&g, "tutorial completed"));
  const std::vector<TutorialStep> want = {TutorialStep::kWelcome, TutorialStep::kApproach, TutorialStep::kLetGo,
                                          TutorialStep::kPush,    TutorialStep::kReturned, TutorialStep::kDone};
  EXPECT_EQ(g.tutorial_history(), want);
  const std::vector<Phase> phases = {Phase::kTutorial, Phase::kStart};
  EXPECT_EQ(g.history(), phases);
  // Remembered for bo, and not a training session.
  const nlohmann::json j = nlohmann::json::parse(Slurp(TutorialFile(dir_.path() + "/sessions", "bo")));
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["operator"], "bo");
  EXPECT_TRUE(g.sessions().empty());
  EXPECT_TRUE(ListSessions(dir_.path() + "/sessions", "bo").empty());
  Game again(Options("bo"));
  EXPECT_EQ(again.phase(), Phase::kStart);
  EXPECT_EQ(again.tutorial_step(), TutorialStep::kDone);
  EXPECT_FALSE(OnScreen(&again, "FIRST FLIGHT"));
  // Another operator is offered it.
  Game other(Options("cy"));
  EXPECT_EQ(other.phase(), Phase::kTutorial);
}

TEST_F(Tutorial, KOrEscSkipsItAndTheSkipIsRemembered) {
  Game g(Options("dee"));
  ASSERT_EQ(g.phase(), Phase::kTutorial);
  Press(SDL_SCANCODE_K, &g);
  EXPECT_EQ(g.phase(), Phase::kStart);
  EXPECT_TRUE(OnScreen(&g, "tutorial skipped"));
  EXPECT_EQ(nlohmann::json::parse(Slurp(TutorialFile(dir_.path() + "/sessions", "dee")))["outcome"], "skipped");
  EXPECT_EQ(Game(Options("dee")).phase(), Phase::kStart);
  // Esc in the middle of its flight skips it too.
  Game h(Options("eve"));
  Press(SDL_SCANCODE_RETURN, &h);
  ASSERT_EQ(h.tutorial_step(), TutorialStep::kApproach);
  for (int i = 0; i < 30; ++i) Frame(&h);
  Press(SDL_SCANCODE_ESCAPE, &h);
  EXPECT_EQ(h.phase(), Phase::kStart);
  EXPECT_EQ(h.trial(), nullptr);
  EXPECT_EQ(Game(Options("eve")).phase(), Phase::kStart);
  // Off: not shown, nothing remembered; on: shown even to an operator who has done it.
  GameOptions off = Options("fay");
  off.tutorial = GameOptions::Tutorial::kOff;
  EXPECT_EQ(Game(off).phase(), Phase::kStart);
  EXPECT_FALSE(fs::exists(TutorialFile(dir_.path() + "/sessions", "fay")));
  GameOptions on = Options("dee");
  on.tutorial = GameOptions::Tutorial::kOn;
  EXPECT_EQ(Game(on).phase(), Phase::kTutorial);
  // Without a sessions root it could not be remembered: auto does not offer it.
  GameOptions unrecorded = Options("gus");
  unrecorded.sessions_root.clear();
  EXPECT_EQ(Game(unrecorded).phase(), Phase::kStart);
}

TEST(TutorialFile, ACorruptOneIsNamedWithItsField) {
  TempDir dir;
  const std::string root = dir.path() + "/sessions";
  RecordTutorial(root, "ana", "completed", "2026-01-01 00:00:00");
  EXPECT_TRUE(TutorialDone(root, "ana"));
  EXPECT_FALSE(TutorialDone(root, "bob"));
  auto expect_bad = [&](const std::string& text, const std::string& field) {
    std::ofstream(TutorialFile(root, "ana")) << text;
    try {
      TutorialDone(root, "ana");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(TutorialFile(root, "ana") + ": " + field), std::string::npos) << e.what();
    }
  };
  expect_bad(R"({"format": "skystop-tutorial/1", "operator": "ana", "outcome": "maybe", "when": ""})", "field 'outcome'");
  expect_bad(R"({"format": "skystop-tutorial/1", "operator": "bob", "outcome": "skipped", "when": ""})", "field 'operator'");
  expect_bad(R"({"format": "skystop-tutorial/2", "operator": "ana", "outcome": "skipped", "when": ""})", "field 'format'");
  expect_bad(R"({"format": "skystop-tutorial/1", "operator": "ana", "outcome": "skipped"})", "field 'when'");
  expect_bad(R"({"format": "skystop-tutorial/1", )", "corrupt");
  // The game refuses to start on it rather than guess.
  GameOptions go;
  go.sessions_root = root;
  go.operator_name = "ana";
  go.tutorial = GameOptions::Tutorial::kAuto;
  EXPECT_THROW(Game{go}, InputError);
}

}  // namespace
}  // namespace skystop::game

namespace {

using namespace skystop_test;

// Through the binary: a script gets the tutorial only when asked; auto shows it once per
// operator; the flags are checked; a corrupt tutorial file exits 2 naming it.
TEST(TutorialCli, AutoOncePerOperatorFlagsCheckedCorruptFileExits2) {
  TempDir d;
  const std::string env = "XDG_DATA_HOME=" + d.path() + "/xdg";
  const std::string script = d.Write("s.csv", "0.2,skip_tutorial\n0.5,quit\n");
  auto play = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"play", "--script", script, "--size", "128x72", "--operator", "ana",
                                     "--world", "warehouse"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunSkystop(args, {env, "SDL_VIDEODRIVER=offscreen"});
  };
  Result r = play({});
  if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("phases: start quit"), std::string::npos) << "a script gets no tutorial unasked: " << r.out;
  r = play({"--tutorial", "auto"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("phases: tutorial start quit"), std::string::npos) << r.out;
  const std::string file = d.path() + "/xdg/skystop/sessions/ana/tutorial.json";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_NE(Slurp(file).find("\"skipped\""), std::string::npos);
  r = play({"--tutorial", "auto"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("phases: start quit"), std::string::npos) << "shown once per operator: " << r.out;
  r = play({"--tutorial", "on"});
  EXPECT_NE(r.out.find("phases: tutorial start quit"), std::string::npos) << r.out;
  r = play({"--tutorial", "on", "--no-tutorial"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--no-tutorial and --tutorial"), std::string::npos) << r.err;
  r = play({"--tutorial", "maybe"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--tutorial: expected auto, on or off"), std::string::npos) << r.err;
  std::ofstream(file) << R"({"format": "skystop-tutorial/1", "operator": "ana", "outcome": 3, "when": ""})";
  r = play({"--tutorial", "auto"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(file + ": field 'outcome'"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err), 1);
}

}  // namespace
