// The debrief of a flight (app/game/debrief.h): a scripted hold whose release and hand-back
// times are known to the control step, the refused push counted with its reason, the same
// debrief from the live game and from the replay of its session, debrief.png drawn with the
// stops lettered, and debrief.json read strictly.
#include "app/game/debrief.h"
#include "app/game/game.h"
#include "app/game/session.h"
#include "engine/columns.h"
#include "engine/csv.h"
#include "engine/errors.h"
#include "engine/render/image_io.h"
#include "tests/app/cli_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace skystop::game {
namespace {

using skystop_test::Slurp;
using skystop_test::TempDir;
namespace fs = std::filesystem;

constexpr double kFrame = 1.0 / 60;

InputFrame Sticky(double left) {
  InputFrame f{{}, true, {}, "script", ""};
  f.sticks[Axis::kLeft] = left;
  return f;
}

/// One warehouse flight with one stop and a hold flown to a known plan: full stick at the
/// wall 2.7 m to the right until the hold begins, kept pushed for `keep` s, centred for 0.3 s,
/// pushed at the wall again for 0.3 s (refused), centred, then away from it until control
/// returns; then the flight is ended. Returns the frame times (trial time) of each move.
struct HoldPlan {
  double keep = 0.5;
  double t_centred = NAN, t_push_away = NAN;
};

std::unique_ptr<Game> FlyAHold(const TempDir& dir, HoldPlan* plan) {
  GameOptions go;
  go.sessions_root = dir.path() + "/sessions";
  go.countdown = 0;
  go.max_time = 30;
  go.arena = 1;  // warehouse
  go.stamp = [] { return std::string("20260101-000000"); };
  auto g = std::make_unique<Game>(go);
  g->Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, kFrame);
  g->Update(InputFrame{}, kFrame);
  EXPECT_EQ(g->phase(), Phase::kFlight);
  for (int i = 0; i < 60; ++i) g->Update(Sticky(0), kFrame);  // 1 s of hover: the map fills
  auto held = [&] { return g->trial()->supervisor().state() == safety::SupervisorState::kHolding; };
  for (int i = 0; i < 60 * 8 && !held() && g->phase() == Phase::kFlight; ++i) g->Update(Sticky(-1), kFrame);
  EXPECT_TRUE(held()) << "no hold at the wall";
  const int keep_frames = static_cast<int>(std::lround(plan->keep / kFrame));
  for (int i = 0; i < keep_frames; ++i) g->Update(Sticky(-1), kFrame);
  plan->t_centred = g->trial()->t();  // the next frame's first step sees centred sticks
  for (int i = 0; i < 18; ++i) g->Update(Sticky(0), kFrame);
  for (int i = 0; i < 18; ++i) g->Update(Sticky(-1), kFrame);  // at the wall again: refused
  for (int i = 0; i < 18; ++i) g->Update(Sticky(0), kFrame);
  plan->t_push_away = g->trial()->t();
  for (int i = 0; i < 120 && held(); ++i) g->Update(Sticky(0.6), kFrame);
  EXPECT_FALSE(held()) << "pushing away from the wall was not accepted";
  for (int i = 0; i < 30; ++i) g->Update(Sticky(0), kFrame);
  g->Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, kFrame);  // end the flight
  EXPECT_EQ(g->phase(), Phase::kResult);
  return g;
}

TEST(Debrief, AScriptedHoldGivesItsReleaseAndHandBackTimesToTheStep) {
  TempDir dir;
  HoldPlan plan;
  const std::unique_ptr<Game> g = FlyAHold(dir, &plan);
  const Debrief& d = g->debrief();
  ASSERT_EQ(d.stops.size(), 1u) << "one stop at the wall";
  const StopDebrief& s = d.stops[0];
  const double dt = g->trial()->dt();
  EXPECT_EQ(d.dt, dt);
  EXPECT_EQ(s.letter, "A");
  const TrialSummary& sum = g->trial()->Summary();
  EXPECT_EQ(s.speed_mps, sum.stops[0].record.speed_mps);
  EXPECT_EQ(s.t_s, sum.stops[0].record.t);
  EXPECT_GT(s.speed_mps, 1.0);
  ASSERT_TRUE(std::isfinite(s.hold_start_s));
  EXPECT_GT(s.hold_start_s, s.t_s);
  // The release: the first step of the frame after plan.t_centred; the hold began at most a
  // frame before the pushing frames were counted.
  ASSERT_TRUE(std::isfinite(s.time_to_release_s));
  EXPECT_NEAR(s.time_to_release_s, plan.t_centred - s.hold_start_s, 0.5 * dt);
  EXPECT_GE(s.time_to_release_s, plan.keep - 1e-9);
  EXPECT_LE(s.time_to_release_s, plan.keep + kFrame + dt);
  // The push away is accepted on its first step.
  ASSERT_TRUE(std::isfinite(s.time_to_accepted_push_s));
  EXPECT_NEAR(s.time_to_accepted_push_s, plan.t_push_away - s.hold_start_s, 0.5 * dt);
  EXPECT_EQ(s.Ending(), "control returned");
  // One refused push (at the wall, after the release), with its reason; the counts are the
  // summary's refusals.
  EXPECT_EQ(s.RefusedTotal(), 1);
  EXPECT_EQ(s.RefusedTotal(), sum.stops[0].cost.refusals);
  EXPECT_NE(RefusalSummary(s), "");
  // The result screen says it.
  render::Scene scene;
  g->BuildFrame(640, 360, &scene);
  bool headline = false, line = false;
  char want[64];
  std::snprintf(want, sizeof want, "let go after %.2f s", s.time_to_release_s);
  for (const std::string& l : g->screen_text()) {
    headline |= l.find("DEBRIEF: 1 safety stop") != std::string::npos;
    line |= l.find("A  at ") != std::string::npos && l.find(want) != std::string::npos && l.find("1 refused") != std::string::npos;
  }
  EXPECT_TRUE(headline);
  EXPECT_TRUE(line) << want;

  // The session holds it; the replay of the session computes the same, byte for byte.
  ASSERT_EQ(g->sessions().size(), 1u);
  const std::string sd = g->sessions()[0];
  ASSERT_TRUE(fs::exists(sd + "/debrief.json"));
  const std::string recorded = Slurp(sd + "/debrief.json");
  EXPECT_EQ(recorded, DebriefJson(d));
  const Session rec = LoadSession(sd, true);
  ASSERT_TRUE(rec.has_debrief);
  EXPECT_EQ(CompareDebriefs(rec.debrief, d), "");
  DebriefRecorder replayed;
  ReplaySession(rec, [&](const Trial& t) { replayed.Observe(t); });
  EXPECT_EQ(DebriefJson(replayed.debrief()), recorded);
  const nlohmann::json j = nlohmann::json::parse(recorded);
  EXPECT_EQ(j["stops"][0]["refused_pushes"], 1);
  EXPECT_TRUE(j["stops"][0]["time_to_release_s"].is_number());

  // debrief.png: a valid PNG of the flight.
  render::RgbImage img;
  ASSERT_TRUE(render::ReadPng(sd + "/debrief.png", &img)) << "no debrief.png (is gnuplot installed?)";
  EXPECT_GT(img.width, 500);
  EXPECT_GT(img.height, 300);
}

// After a rewind the debrief is the flight as finally flown: a stop rewound over is gone,
// and the session recorded after it holds the debrief its replay computes.
TEST(Debrief, ARewindTakesTheDebriefBackWithTheFlight) {
  TempDir dir;
  GameOptions go;
  go.sessions_root = dir.path() + "/sessions";
  go.countdown = 0;
  go.max_time = 20;
  go.arena = 1;  // warehouse
  go.stamp = [] { return std::string("20260101-000000"); };
  Game g(go);
  g.Update(InputFrame{{}, true, {Action::kConfirm}, "script", ""}, kFrame);
  g.Update(InputFrame{}, kFrame);
  for (int i = 0; i < 60 * 4; ++i) g.Update(Sticky(0), kFrame);  // 4 s of hover: a state to go back to
  auto held = [&] { return g.trial()->supervisor().state() == safety::SupervisorState::kHolding; };
  for (int i = 0; i < 60 * 6 && !held(); ++i) g.Update(Sticky(-1), kFrame);
  ASSERT_TRUE(held());
  ASSERT_EQ(g.debrief().stops.size(), 1u);
  const double stop_t = g.debrief().stops[0].t_s;
  // Let go, ask for safety off (it waits for the hand-back), push away: control returned, off
  // in force; then full stick at the wall: a collision within 3 s of the stop.
  for (int i = 0; i < 3; ++i) g.Update(Sticky(0), kFrame);
  g.Update(InputFrame{{}, true, {Action::kSafety, Action::kSafety, Action::kSafety}, "script", ""}, kFrame);
  for (int i = 0; i < 60 && held(); ++i) g.Update(Sticky(0.6), kFrame);
  ASSERT_FALSE(held());
  for (int i = 0; i < 60 * 3 && g.phase() == Phase::kFlight; ++i) g.Update(Sticky(-1), kFrame);
  ASSERT_EQ(g.phase(), Phase::kResult);
  ASSERT_TRUE(g.trial()->Summary().collided);
  ASSERT_LT(g.trial()->Summary().collision.t - stop_t, kRewindSeconds) << "the rewind must go back past the stop";
  ASSERT_EQ(g.debrief().stops.size(), 1u);
  ASSERT_TRUE(g.CanRewind());
  g.Update(InputFrame{{}, true, {Action::kRewind}, "script", ""}, kFrame);
  ASSERT_EQ(g.phase(), Phase::kPaused);
  ASSERT_LT(g.trial()->t(), stop_t);
  EXPECT_TRUE(g.debrief().stops.empty()) << "the stop rewound over is not in the debrief";
  // Fly on, hovering, and end: the recorded session's debrief is its replay's.
  g.Update(InputFrame{{}, true, {Action::kPause}, "script", ""}, kFrame);
  for (int i = 0; i < 60; ++i) g.Update(Sticky(0), kFrame);
  g.Update(InputFrame{{}, true, {Action::kCancel}, "script", ""}, kFrame);
  ASSERT_EQ(g.sessions().size(), 2u);
  const Session rec = LoadSession(g.sessions()[1], true);
  ASSERT_TRUE(rec.has_debrief);
  EXPECT_TRUE(rec.debrief.stops.empty());
  DebriefRecorder replayed;
  ReplaySession(rec, [&](const Trial& t) { replayed.Observe(t); });
  EXPECT_EQ(DebriefJson(replayed.debrief()), Slurp(g.sessions()[1] + "/debrief.json"));
}

// debrief.png has the stops' letters: drawn with and without the stops, the figure differs
// and the lettered one has more black (the letters and the stop rings).
TEST(DebriefFigure, TheStopsAreLetteredOnTheTrack) {
  TempDir dir;
  HoldPlan plan;
  const std::unique_ptr<Game> g = FlyAHold(dir, &plan);
  const std::string sd = g->sessions().at(0);
  const Session rec = LoadSession(sd, false);
  DebriefFigureInputs fi;
  fi.world = &g->trial()->world();
  fi.state_csv = sd + "/state.csv";
  fi.label = "test";
  Debrief none = g->debrief();
  none.stops.clear();
  ASSERT_EQ(WriteDebriefFigure(dir.path() + "/with.png", g->debrief(), fi), "");
  ASSERT_EQ(WriteDebriefFigure(dir.path() + "/without.png", none, fi), "");
  render::RgbImage a, b;
  ASSERT_TRUE(render::ReadPng(dir.path() + "/with.png", &a));
  ASSERT_TRUE(render::ReadPng(dir.path() + "/without.png", &b));
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  auto dark = [](const render::RgbImage& im) {
    long n = 0;
    for (size_t i = 0; i + 2 < im.rgb.size(); i += 3) n += im.rgb[i] < 40 && im.rgb[i + 1] < 40 && im.rgb[i + 2] < 40;
    return n;
  };
  EXPECT_NE(a.rgb, b.rgb);
  EXPECT_GT(dark(a), dark(b) + 50) << "the letter and the stop's ring are black";
  // The session's own figure is the lettered one.
  render::RgbImage own;
  ASSERT_TRUE(render::ReadPng(sd + "/debrief.png", &own));
  EXPECT_GT(dark(own), dark(b) + 50);
}

// debrief.json is read strictly: each bad field is named, with what was expected.
TEST(DebriefFile, BadFieldsAreNamed) {
  TempDir dir;
  Debrief d;
  d.dt = 0.002;
  StopDebrief s;
  s.letter = "A";
  s.t_s = 4;
  s.speed_mps = 1.9;
  s.x_m = 1;
  s.y_m = 2;
  s.trigger = "c_stop";
  s.hold_start_s = 4.5;
  s.time_to_release_s = 0.25;
  s.time_to_accepted_push_s = 1.5;
  s.refused = {1, 0, 2, 0};
  d.stops.push_back(s);
  const std::string good = DebriefJson(d);
  const std::string path = dir.Write("debrief.json", good);
  const Debrief back = ReadDebrief(path);
  EXPECT_EQ(CompareDebriefs(d, back), "");
  EXPECT_EQ(DebriefJson(back), good);
  auto expect_bad = [&](const std::function<void(nlohmann::json*)>& edit, const std::string& field) {
    nlohmann::json j = nlohmann::json::parse(good);
    edit(&j);
    const std::string p = dir.Write("bad.json", j.dump());
    try {
      ReadDebrief(p);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p + ": field '" + field + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
    }
  };
  expect_bad([](nlohmann::json* j) { (*j)["format"] = "skystop-debrief/9"; }, "format");
  expect_bad([](nlohmann::json* j) { j->erase("dt"); }, "dt");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["speed_mps"] = -1; }, "stops[0].speed_mps");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["speed_mps"] = "fast"; }, "stops[0].speed_mps");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["stop"] = "B"; }, "stops[0].stop");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["time_to_release_s"] = -0.1; }, "stops[0].time_to_release_s");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["time_to_accepted_push_s"] = 0.1; },
             "stops[0].time_to_accepted_push_s");  // before the release
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["refused_pushes"] = 4; }, "stops[0].refused_pushes");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["refused"]["path"] = 1.5; }, "stops[0].refused.path");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["refused"]["sideways"] = 1; }, "stops[0].refused.sideways");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["ended"] = "control returned!"; }, "stops[0].ended");
  expect_bad([](nlohmann::json* j) { (*j)["stops"][0]["trigger"] = "\x1b]0;hi\x07"; }, "stops[0].trigger");
  // A truncated file names the file.
  const std::string cut = dir.Write("cut.json", good.substr(0, good.size() / 2));
  EXPECT_THROW(ReadDebrief(cut), InputError);
}

}  // namespace
}  // namespace skystop::game

namespace {

using namespace skystop_test;

// Through the binary: a scripted flight with a hold at the warehouse wall; `sessions --json`
// and `--csv` parse and hold debrief.json's values; a session without a debrief (recorded
// before them) is listed and said to be without one, and `replay --write-debrief` computes
// the very file the live flight wrote; a corrupt debrief.json exits 2 naming file and field.
TEST(SessionsDebrief, JsonAndCsvHoldEachStopAndOldSessionsAreListed) {
  TempDir d;
  const std::string env = "XDG_DATA_HOME=" + d.path() + "/xdg";
  const std::string script = d.Write("s.csv",
                                     "0.5,confirm\n"
                                     "3.6,left,-1\n"  // at the wall 2.7 m to the right: stopped, held
                                     "8.5,left,0\n"   // let go
                                     "9.0,left,1\n"   // away: control returned
                                     "9.8,left,0\n"
                                     "11.0,cancel\n"
                                     "11.2,quit\n");
  const Result play = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "ana", "--world",
                                  "warehouse"},
                                 {env, "SDL_VIDEODRIVER=offscreen"});
  if (play.code == 1 && play.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << play.err;
  ASSERT_EQ(play.code, 0) << play.err;
  std::string dir;
  for (const auto& e : fs::directory_iterator(d.path() + "/xdg/skystop/sessions/ana"))
    if (e.is_directory()) dir = e.path().string();
  ASSERT_FALSE(dir.empty());
  const std::string recorded = Slurp(dir + "/debrief.json");
  const skystop::game::Debrief db = skystop::game::ReadDebrief(dir + "/debrief.json");
  ASSERT_EQ(db.stops.size(), 1u);
  const skystop::game::StopDebrief& s = db.stops[0];
  // The hold as scripted: let go 4.9 s after the push began (8.5 - 3.6), the stop and its
  // trajectory before that; control back about 0.5 s after the release.
  ASSERT_TRUE(std::isfinite(s.time_to_release_s) && std::isfinite(s.time_to_accepted_push_s));
  EXPECT_NEAR(s.time_to_accepted_push_s - s.time_to_release_s, 0.5, 1.0 / 60 + 2 * db.dt);
  EXPECT_NEAR(s.hold_start_s + s.time_to_release_s, 8.5 - 3.5, 1.0 / 60 + 2 * db.dt);  // the flight began at 3.5 s

  Result r = RunSkystop({"sessions", "--json"}, {env});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["sessions"].size(), 1u);
  const nlohmann::json& js = j["sessions"][0];
  EXPECT_EQ(js["id"], fs::path(dir).filename().string());
  EXPECT_EQ(js["debrief"], "debrief.json");
  ASSERT_EQ(js["stops"].size(), 1u);
  const nlohmann::json& st = js["stops"][0];
  EXPECT_EQ(st["stop"], "A");
  EXPECT_EQ(st["speed_mps"].get<double>(), s.speed_mps);
  EXPECT_EQ(st["time_to_release_s"].get<double>(), s.time_to_release_s);
  EXPECT_EQ(st["time_to_accepted_push_s"].get<double>(), s.time_to_accepted_push_s);
  EXPECT_EQ(st["refused_pushes"].get<int>(), s.RefusedTotal());
  for (const char* k : {"c_stop", "always_stop", "path", "ahead"}) EXPECT_TRUE(st["refused"][k].is_number_integer()) << k;
  EXPECT_EQ(st["ended"], "control returned");

  r = RunSkystop({"sessions", "--csv"}, {env});
  ASSERT_EQ(r.code, 0) << r.err;
  const skystop::CsvTable t = skystop::ParseCsv(r.out, "stdout");
  ASSERT_EQ(t.rows.size(), 1u);
  for (const char* c : {"session", "stop", "speed_mps", "time_to_release_s", "time_to_accepted_push_s", "refused_pushes",
                        "refused_c_stop", "refused_always_stop", "refused_path", "refused_ahead"})
    ASSERT_GE(t.Col(c), 0) << c;
  EXPECT_EQ(t.rows[0][t.Col("stop")], "A");
  EXPECT_NEAR(std::stod(t.rows[0][t.Col("speed_mps")]), s.speed_mps, 5e-4);
  EXPECT_NEAR(std::stod(t.rows[0][t.Col("time_to_release_s")]), s.time_to_release_s, 5e-4);
  EXPECT_NEAR(std::stod(t.rows[0][t.Col("time_to_accepted_push_s")]), s.time_to_accepted_push_s, 5e-4);
  EXPECT_EQ(t.rows[0][t.Col("refused_pushes")], std::to_string(s.RefusedTotal()));
  EXPECT_EQ(r.err, "");
  // Every column is described (units for every CSV).
  for (const std::string& c : t.header) {
    skystop::ColumnInfo info;
    EXPECT_TRUE(skystop::DescribeColumn(c, &info)) << c;
  }

  // A session from before debriefs: listed, said to be without one; the replay computes it.
  fs::remove(dir + "/debrief.json");
  fs::remove(dir + "/debrief.png");
  r = RunSkystop({"sessions", "--json"}, {env});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json old = nlohmann::json::parse(r.out)["sessions"][0];
  EXPECT_TRUE(old["debrief"].is_null());
  EXPECT_TRUE(old["stops"].is_null());
  EXPECT_NE(old["debrief_missing"].get<std::string>().find("--write-debrief"), std::string::npos);
  r = RunSkystop({"sessions", "--csv"}, {env});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(skystop::ParseCsv(r.out, "stdout").rows.size(), 0u);
  EXPECT_NE(r.err.find("1 session without a debrief"), std::string::npos) << r.err;
  r = RunSkystop({"sessions"}, {env});
  EXPECT_EQ(r.code, 0) << r.err;
  r = RunSkystop({"replay", dir});
  EXPECT_NE(r.out.find("debrief: none recorded"), std::string::npos) << r.out;
  r = RunSkystop({"replay", dir, "--write-debrief"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(dir + "/debrief.json"), recorded) << "the replay's debrief is the live flight's";
  EXPECT_TRUE(fs::exists(dir + "/debrief.png"));
  r = RunSkystop({"replay", dir});
  EXPECT_NE(r.out.find("debrief matches"), std::string::npos) << r.out;
  r = RunSkystop({"replay", dir, "--write-debrief", "--set", "safety.beta=0.4"});
  EXPECT_EQ(r.code, 2);

  // Corrupt: exit 2, one line naming the file and the field.
  nlohmann::json bad = nlohmann::json::parse(recorded);
  bad["stops"][0]["time_to_release_s"] = "soon\x1b[31m";
  std::ofstream(dir + "/debrief.json") << bad.dump(2);
  for (const char* flag : {"--json", "--csv"}) {
    r = RunSkystop({"sessions", flag}, {env});
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_NE(r.err.find(dir + "/debrief.json: field 'stops[0].time_to_release_s': expected seconds >= 0 or null"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "escaped before the terminal";
    EXPECT_EQ(Lines(r.err), 1);
  }
}

// Text from the session files reaches the terminal escaped: an operator name with an escape
// sequence and a bidi override, in every listing.
TEST(SessionsDebrief, TextFromTheFilesIsEscaped) {
  TempDir d;
  const std::string env = "XDG_DATA_HOME=" + d.path() + "/xdg";
  const std::string script = d.Write("s.csv", "0.1,confirm\n3.3,cancel\n3.4,quit\n");
  const Result play = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "ana", "--world",
                                  "warehouse"},
                                 {env, "SDL_VIDEODRIVER=offscreen"});
  if (play.code == 1 && play.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << play.err;
  ASSERT_EQ(play.code, 0) << play.err;
  std::string dir;
  for (const auto& e : fs::directory_iterator(d.path() + "/xdg/skystop/sessions/ana"))
    if (e.is_directory()) dir = e.path().string();
  nlohmann::json sj = nlohmann::json::parse(Slurp(dir + "/session.json"));
  sj["started"] = "2026\x1b]0;pwned\x07-01-01 \xe2\x80\xae" "evil";
  std::ofstream(dir + "/session.json") << sj.dump(2);
  for (const char* flag : {"--json", "--csv"}) {
    const Result r = RunSkystop({"sessions", flag}, {env});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << flag;
    EXPECT_EQ(r.out.find("\xe2\x80\xae"), std::string::npos) << flag;
  }
  const Result r = RunSkystop({"sessions", "--json"}, {env});
  EXPECT_EQ(nlohmann::json::parse(r.out)["sessions"][0]["started"], sj["started"]) << "JSON escapes parse back exactly";
}

}  // namespace
