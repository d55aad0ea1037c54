// The real binary: `skystop play --script` records a session, `skystop replay` says it
// matches (and names the field when it does not), `skystop sessions` lists it with the
// trend and best times, and corrupt or truncated session files exit 2 naming file and line.
#include "tests/app/cli_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace {

using namespace skystop_test;

std::string Env(const TempDir& d) { return "XDG_DATA_HOME=" + d.path() + "/xdg"; }

// One short scripted flight through the binary (offscreen window), recorded under d.
std::string Record(const TempDir& d, Result* r) {
  const std::string script = d.Write("s.csv",
                                     "0.1,confirm\n"
                                     "3.2,forward,0.8\n"
                                     "3.2,left,0.2\n"
                                     "5.0,cancel\n"
                                     "5.1,quit\n");
  *r = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "ana", "--world", "warehouse",
                   "--seed", "3"},
                  {Env(d), "SDL_VIDEODRIVER=offscreen"});
  const std::string root = d.path() + "/xdg/skystop/sessions/ana";
  if (!fs::is_directory(root)) return "";
  for (const auto& e : fs::directory_iterator(root)) return e.path().string();
  return "";
}

class Sessions : public ::testing::Test {
 protected:
  void SetUp() override {
    Result r;
    session_ = Record(dir_, &r);
    if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_FALSE(session_.empty()) << r.out << r.err;
    EXPECT_NE(r.out.find("phases: start countdown flight result quit"), std::string::npos) << r.out;
  }
  TempDir dir_;
  std::string session_;
};

TEST_F(Sessions, RecordedFlightReplaysAndLists) {
  for (const char* f : {"session.json", "inputs.csv", "state.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(session_ + "/" + f)) << f;
  // The units of the session's CSVs, column by column (issue 14: units for every CSV).
  const nlohmann::json sj = nlohmann::json::parse(Slurp(session_ + "/session.json"));
  for (const char* f : {"inputs.csv", "state.csv"}) {
    ASSERT_TRUE(sj.contains("columns") && sj["columns"].contains(f)) << f;
    std::ifstream in(session_ + "/" + f);
    std::string header, names;
    std::getline(in, header);
    for (const auto& c : sj["columns"][f]) {
      names += (names.empty() ? "" : ",") + c["name"].get<std::string>();
      EXPECT_TRUE(c["unit"].is_string()) << f << ": " << c["name"];
    }
    EXPECT_EQ(names, header) << f;
  }
  EXPECT_TRUE(std::regex_search(fs::path(session_).filename().string(), std::regex("^\\d{8}-\\d{6}-3$")))
      << session_;
  Result r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("replay matches"), std::string::npos) << r.out << r.err;
  EXPECT_EQ(r.err, "");

  r = RunSkystop({"sessions", "--operator", "ana"}, {Env(dir_)});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("warehouse"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("interventions/min"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("personal bests per arena and safety mode"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("trend per arena and safety mode"), std::string::npos) << r.out;
  // The row: its id, the modes flown, the outcome (quit: the script pressed Esc), the
  // recorded score (0 for a quit flight), and the directory to replay.
  const std::string id = fs::path(session_).filename().string();
  const nlohmann::json sj2 = nlohmann::json::parse(Slurp(session_ + "/session.json"));
  ASSERT_TRUE(sj2.contains("score"));
  EXPECT_EQ(sj2["score"].get<long>(), 0);
  EXPECT_TRUE(std::regex_search(r.out, std::regex(id + " .* warehouse +on +timeout \\(quit\\) .* 0  " + session_)))
      << r.out;
  // replay takes the id.
  Result byid = RunSkystop({"replay", id}, {Env(dir_)});
  EXPECT_EQ(byid.code, 0) << byid.err;
  EXPECT_NE(byid.out.find("replay matches"), std::string::npos) << byid.out << byid.err;
  byid = RunSkystop({"replay", "19990101-000000-9"}, {Env(dir_)});
  EXPECT_EQ(byid.code, 2);
  EXPECT_NE(byid.err.find("no session of that id under"), std::string::npos) << byid.err;
  EXPECT_EQ(Lines(byid.err), 1);
  r = RunSkystop({"sessions", "--operator", "nobody"}, {Env(dir_)});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("no sessions"), std::string::npos);
}

// From the result screen, V saves the flight as a video: `skystop replay` in a child
// process renders it into the session directory; play waits for it before it exits.
TEST(SaveVideo, TheResultScreenSavesTheFlightAsAnMp4InItsSession) {
  TempDir d;
  const std::string script = d.Write("s.csv",
                                     "0.1,confirm\n"
                                     "3.2,forward,0.8\n"
                                     "5.0,cancel\n"
                                     "5.2,save_video\n"
                                     "5.4,quit\n");
  const Result r = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "ana", "--world", "warehouse",
                               "--seed", "3"},
                              {Env(d), "SDL_VIDEODRIVER=offscreen"});
  if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("video saved: (\\S+flight.mp4)"))) << r.out << r.err;
  const std::string mp4 = m[1];
  ASSERT_TRUE(fs::exists(mp4));
  EXPECT_GT(fs::file_size(mp4), 1000u);
  // About 2 s of flight at 30 fps (the countdown is not flown), plus the held last frames.
  const std::string probe = d.path() + "/probe.txt";
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
                          "-of csv=p=0 '" + mp4 + "' > '" + probe + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const int frames = std::stoi(Slurp(probe));
  EXPECT_GT(frames, 40);
  EXPECT_LT(frames, 120);
}

TEST_F(Sessions, TamperedSummaryIsReportedAsDivergence) {
  std::string s = Slurp(session_ + "/summary.json");
  const std::regex re("\"distance_flown_m\": [0-9.]+");
  s = std::regex_replace(s, re, "\"distance_flown_m\": 1234.5");
  std::ofstream(session_ + "/summary.json") << s;
  const Result r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.err.find("replay DIVERGED: field distance_flown_m recorded 1234.5, replayed"), std::string::npos)
      << r.err;
  EXPECT_EQ(Lines(r.err), 1);
}

// A session recorded by an older build lacks the summary fields added since: its replay
// still matches on every field it has.
TEST_F(Sessions, OlderSummaryWithoutNewerFieldsStillMatches) {
  std::string s = Slurp(session_ + "/summary.json");
  s = std::regex_replace(s, std::regex(",\\s*\"intervention_time_s\": [0-9.]+"), "");
  s = std::regex_replace(s, std::regex(",\\s*\"controlled_mean_speed_mps\": [0-9.]+"), "");
  ASSERT_EQ(s.find("intervention_time_s"), std::string::npos);
  std::ofstream(session_ + "/summary.json") << s;
  const Result r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("replay matches"), std::string::npos) << r.out << r.err;
}

TEST_F(Sessions, TruncatedOrCorruptFilesExit2NamingFileAndLine) {
  // inputs.csv cut short: the replay refuses, naming the file and the line where it ends.
  std::string in = Slurp(session_ + "/inputs.csv");
  const size_t cut = in.find('\n', in.size() / 2);
  std::ofstream(session_ + "/inputs.csv") << in.substr(0, cut + 1);
  Result r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("inputs\\.csv:\\d+: truncated"))) << r.err;
  EXPECT_EQ(Lines(r.err), 1);

  // A garbled row.
  std::ofstream(session_ + "/inputs.csv") << "step,forward,left,up,yaw_rate\n0,0,0,0,0\n1,0,x,0,0\n";
  r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("inputs.csv:3:"), std::string::npos) << r.err;

  // summary.json cut in the middle: both commands refuse, naming it and a line.
  const std::string sum = Slurp(session_ + "/summary.json");
  std::ofstream(session_ + "/summary.json") << sum.substr(0, sum.size() / 2);
  r = RunSkystop({"sessions"}, {Env(dir_)});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("summary\\.json:\\d+: corrupt or truncated"))) << r.err;
  EXPECT_EQ(Lines(r.err), 1);
  r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 2);

  // session.json with a field of the wrong type.
  std::string sj = Slurp(session_ + "/session.json");
  sj = std::regex_replace(sj, std::regex("\"seed\": 3"), "\"seed\": \"three\"");
  std::ofstream(session_ + "/session.json") << sj;
  r = RunSkystop({"replay", session_});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(std::regex_search(r.err, std::regex("session\\.json:\\d+: field 'seed'"))) << r.err;

  // A safety toggle naming an unknown method, or a step beyond the flight.
  sj = Slurp(session_ + "/session.json");
  sj = std::regex_replace(sj, std::regex("\"seed\": \"three\""), "\"seed\": 3");
  for (const char* bad : {"[{\"step\": 1, \"safety\": \"maybe\"}]", "[{\"step\": 99999999, \"safety\": \"off\"}]"}) {
    std::ofstream(session_ + "/session.json")
        << std::regex_replace(sj, std::regex("\"safety_changes\": \\[\\]"), std::string("\"safety_changes\": ") + bad);
    r = RunSkystop({"replay", session_});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_TRUE(std::regex_search(r.err, std::regex("session\\.json:\\d+: field 'safety_changes'"))) << r.err;
    EXPECT_EQ(Lines(r.err), 1);
  }

  r = RunSkystop({"replay", dir_.path() + "/nope"});
  EXPECT_EQ(r.code, 2);
}

// `skystop gamepad` with no pad says so (exit 1); a preset is written without one and reads
// back; bad flags exit 2. `play --input gamepad` with no pad says so too.
TEST(GamepadCommand, NoPadIsSaidPresetsAreWrittenBadFlagsExit2) {
  TempDir d;
  Result r = RunSkystop({"gamepad", "--wait", "0"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("no game controller found"), std::string::npos) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  const std::string out = d.path() + "/mode1.yaml";
  r = RunSkystop({"gamepad", "--preset", "mode1", "--write", out});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(out).find("forward: {stick: lefty"), std::string::npos) << Slurp(out);
  EXPECT_NE(Slurp(out).find("preset: mode1"), std::string::npos);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"gamepad", "--preset", "mode3"}, {"gamepad", "--rest", "0"},
        {"gamepad", "--write", d.path() + "/pad.txt"}, {"gamepad", "--gamepad", "/no/such/pad.yaml"}}) {
    r = RunSkystop(args);
    EXPECT_EQ(r.code, 2) << args[1] << " " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(d.path() + "/pad.txt"));
  r = RunSkystop({"play", "--input", "gamepad", "--max-frames", "3", "--size", "64x48", "--no-record"},
                 {"SDL_VIDEODRIVER=offscreen", Env(d)});
  if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("--input gamepad: no game controller found"), std::string::npos) << r.err;
}

TEST(PlayFlags, BadInputExits2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"play", "--safety", "maybe"}, {"play", "--input", "mouse"},
        {"play", "--size", "big"}, {"play", "--world", "/no/such/world.yaml"}, {"play", "--script", "/no/such.csv"},
        {"play", "--max-speed", "-1"}, {"play", "--operator", "../x"}, {"play", "--forest-density", "5"}}) {
    const Result r = RunSkystop(args, {"SDL_VIDEODRIVER=offscreen"});
    EXPECT_EQ(r.code, 2) << args[1] << " " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
  }
  TempDir d;
  const std::string bad = d.Write("bad.csv", "0.5,confirm\n1.0,jump,1\n");
  const Result r = RunSkystop({"play", "--script", bad}, {"SDL_VIDEODRIVER=offscreen"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.csv:2: unknown input 'jump'"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// interfaces.md section 6: play records its --set in session.json; replay flies with them
// (matching), and a replay's own --set is a what-if that diverges.
TEST(SessionOverrides, PlayRecordsThemAndReplayUsesThem) {
  TempDir d;
  const std::string script = d.Write("s.csv", "0.1,confirm\n3.2,forward,0.8\n5.0,cancel\n5.1,quit\n");
  Result r = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "bo", "--world",
                         "warehouse", "--seed", "3", "--set", "vehicle.control.max_accel_xy=2.5"},
                        {Env(d), "SDL_VIDEODRIVER=offscreen"});
  if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  std::string session;
  for (const auto& e : fs::directory_iterator(d.path() + "/xdg/skystop/sessions/bo")) session = e.path().string();
  ASSERT_FALSE(session.empty());
  EXPECT_NE(Slurp(session + "/session.json").find("\"vehicle.control.max_accel_xy\": 2.5"), std::string::npos)
      << Slurp(session + "/session.json");
  r = RunSkystop({"replay", session});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("replay matches"), std::string::npos) << r.out << r.err;
  r = RunSkystop({"replay", session, "--set", "vehicle.control.max_accel_xy=1.0"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("replay diverged"), std::string::npos) << r.out << r.err;
  ExpectBadInput(RunSkystop({"play", "--script", script, "--set", "operator.speed=1"}, {Env(d), "SDL_VIDEODRIVER=offscreen"}),
                 {"operator.speed", "does not apply to play"});
}

}  // namespace
