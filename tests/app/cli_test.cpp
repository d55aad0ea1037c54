// The real `skystop` binary (interfaces.md section 1): every class of bad input exits 2 with
// one useful line on stderr naming the file and field; `run --json` prints exactly one JSON
// object with the contract's fields; the same seed gives the same output; `--out` writes
// summary.json and trajectory.csv; --help works.
#include "cli_util.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <tuple>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace skystop_test;
using nlohmann::json;

const char* kWorld = kHallWorld;

const char* kPushPilot =
    "type: timeline\n"
    "commands:\n"
    "  - {t: 0.0}\n"
    "  - {t: 0.5, forward: 2.0}\n";

// Replaces the first occurrence of `from` in `s`.
std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    world_ = dir_.Write("world.yaml", kWorld);
    pilot_ = dir_.Write("pilot.yaml", kPushPilot);
  }
  Result RunWorld(const std::string& world_yaml, const std::string& name = "bad_world.yaml") {
    const std::string w = dir_.Write(name, world_yaml);
    return RunSkystop({"run", "--world", w, "--pilot", pilot_});
  }
  TempDir dir_;
  std::string world_, pilot_;
};

// ---------------------------------------------------------------- bad input

TEST_F(Cli, UnknownFlag) {
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--bogus-flag"}), {"--bogus-flag"});
}

TEST_F(Cli, UnknownSubcommand) {
  const Result r = RunSkystop({"fly-to-the-moon"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("fly-to-the-moon"), std::string::npos) << r.err;
}

TEST_F(Cli, MissingWorldFile) {
  const std::string missing = dir_.path() + "/no_such_world.yaml";
  ExpectBadInput(RunSkystop({"run", "--world", missing, "--pilot", pilot_}), {missing});
}

TEST_F(Cli, UnknownWorldKeyNamesTheLine) {
  // Line 6 holds the typo.
  const std::string y = Replace(kWorld, "max_time: 4\n", "max_time: 4\ncolour: red\n");
  const Result r = RunWorld(y);
  ExpectBadInput(r, {"bad_world.yaml:6", "colour"});
}

TEST_F(Cli, UnknownObstacleKeyNamesTheLine) {
  const Result r = RunWorld(Replace(kWorld, "radius: 0.5}", "radius: 0.5, colour: red}"));
  ExpectBadInput(r, {"bad_world.yaml:9", "colour"});
}

TEST_F(Cli, WrongTypeNamesTheField) {
  const Result r = RunWorld(Replace(kWorld, "radius: 0.3", "radius: abc"));
  ExpectBadInput(r, {"bad_world.yaml", "radius", "abc"});
}

TEST_F(Cli, NegativeSizeNamesTheField) {
  const Result r = RunWorld(Replace(kWorld, "size: [1, 2, 2]", "size: [1, -2, 2]"));
  ExpectBadInput(r, {"bad_world.yaml", "size"});
}

TEST_F(Cli, NegativeRadiusNamesTheField) {
  const Result r = RunWorld(Replace(kWorld, "radius: 0.5}", "radius: -0.5}"));
  ExpectBadInput(r, {"bad_world.yaml", "radius"});
}

TEST_F(Cli, StartInsideAnObstacle) {
  const Result r = RunWorld(Replace(kWorld, "position: [-6, 0, 1.5]", "position: [-2, 0, 1.5]"));
  ExpectBadInput(r, {"bad_world.yaml", "start", "position"});
}

TEST_F(Cli, GoalOutsideTheBounds) {
  const Result r = RunWorld(Replace(kWorld, "position: [8, 6, 1.5]", "position: [18, 6, 1.5]"));
  ExpectBadInput(r, {"bad_world.yaml", "goal", "position"});
}

TEST_F(Cli, MissingRequiredWorldKey) {
  const Result r = RunWorld(Replace(kWorld, "goal: {position: [8, 6, 1.5], radius: 1.0}\n", ""));
  ExpectBadInput(r, {"bad_world.yaml", "goal"});
}

TEST_F(Cli, YamlSyntaxError) {
  const Result r = RunWorld(Replace(kWorld, "max_time: 4\n", "max_time: [4\n"));
  ExpectBadInput(r, {"bad_world.yaml"});
}

TEST_F(Cli, PilotWithUnknownType) {
  const std::string p = dir_.Write("bad_pilot.yaml", "type: autopilot\nspeed: 2\n");
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", p}), {"bad_pilot.yaml", "type", "autopilot"});
}

TEST_F(Cli, TimelineWithDecreasingTimes) {
  const std::string p = dir_.Write("bad_pilot.yaml",
                                   "type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 2.0, forward: 1}\n"
                                   "  - {t: 1.0, forward: 0}\n");
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", p}), {"bad_pilot.yaml:5", "t"});
}

TEST_F(Cli, MissingPilotFile) {
  const std::string p = dir_.path() + "/no_pilot.yaml";
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", p}), {p});
}

TEST_F(Cli, BadSafetyValue) {
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--safety", "maybe"}),
                 {"--safety", "maybe"});
}

TEST_F(Cli, SeedNotANumber) {
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--seed", "seven"}), {"--seed"});
}

TEST_F(Cli, NegativeMaxTime) {
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "-3"}), {"--max-time"});
}

// A private copy of the assets with one line of safety.yaml changed.
class BadAssets : public Cli {
 protected:
  std::string CopyAssetsWith(const std::string& from, const std::string& to) {
    const std::string assets = dir_.path() + "/assets";
    fs::copy(SKYSTOP_ASSETS_DIR, assets, fs::copy_options::recursive);
    const std::string safety = assets + "/safety.yaml";
    std::string text = Slurp(safety);
    std::ofstream(safety, std::ios::binary) << Replace(text, from, to);
    return assets;
  }
};

TEST_F(BadAssets, UnmodifiedCopyRuns) {
  // The harness itself: a faithful copy of the assets flies (so the failures below are the
  // edits' doing).
  const std::string assets = CopyAssetsWith("w1: 0.6 ", "w1: 0.6 ");
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "1", "--json"},
                       {"SKYSTOP_ASSETS=" + assets});
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(BadAssets, NegativeWeightInTheSafetyFile) {
  const std::string assets = CopyAssetsWith("w1: 0.6 ", "w1: -0.6 ");
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_}, {"SKYSTOP_ASSETS=" + assets});
  ExpectBadInput(r, {"safety.yaml", "w1"});
}

TEST_F(BadAssets, NanBetaInTheSafetyFile) {
  const std::string assets = CopyAssetsWith("beta: 0.3 ", "beta: .nan ");
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_}, {"SKYSTOP_ASSETS=" + assets});
  ExpectBadInput(r, {"safety.yaml", "beta"});
}

// One input-reading layer (engine/errors.h ReadInputFile, YamlReader::LoadDocument): a
// device, a directory or an oversized file is refused before it is read (`--world /dev/zero`
// read for ever), and what yaml-cpp accepts silently is refused (issue 13).
TEST_F(Cli, InputThatIsNoRegularFileIsRefusedBeforeReading) {
  ExpectBadInput(RunSkystop({"run", "--world", "/dev/zero", "--pilot", pilot_}), {"/dev/zero", "regular file"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", "/dev/zero"}), {"/dev/zero", "regular file"});
  ExpectBadInput(RunSkystop({"run", "--world", dir_.path(), "--pilot", pilot_}), {dir_.path(), "directory"});
}

TEST_F(Cli, DuplicateKeysSecondDocumentsAndListKeysAreRefused) {
  ExpectBadInput(RunWorld(Replace(kWorld, "name: hall\n", "name: hall\nname: other\n")),
                 {"bad_world.yaml:2", "'name'", "twice"});
  ExpectBadInput(RunWorld(std::string(kWorld) + "---\nname: second\n"), {"bad_world.yaml", "second"});
  ExpectBadInput(RunWorld(std::string(kWorld) + "[1, 2]: x\n"), {"bad_world.yaml", "key"});
  // Nested maps too: an obstacle with its radius given twice.
  ExpectBadInput(RunWorld(Replace(kWorld, "radius: 0.3", "radius: 0.3, radius: 0.4")),
                 {"bad_world.yaml", "'radius'", "twice"});
}

// libyaml reads every YAML text before yaml-cpp, which loops for ever on some malformed
// ones ("," and "!tag ," where a value starts, "|--": the fuzzers' finds). Valid YAML still
// reads: a block scalar's text may hold commas and brackets, tags and anchors may stand
// before a value.
TEST_F(Cli, BlockScalarsTagsAndAnchorsAreStillReadAndTheHangingFormsRefused) {
  const std::string ok = dir_.Write("ok_pilot.yaml",
                                    "description: |\n"
                                    "  , a line that starts with a comma ] and brackets {\n"
                                    "\n"
                                    "  [ more\n"
                                    "type: !!str timeline\n"
                                    "commands: &cmds\n"
                                    "  - {t: 0.0}\n"
                                    "  - {t: 0.5, forward: 2.0}\n");
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", ok, "--max-time", "1"});
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* text : {"!a ,", "!.typfl0, up]e1", "&a ,", "description: >\n  x\n, y\n", "k:1`\n|-- #\n ,$o\n"}) {
    SCOPED_TRACE(text);
    const std::string bad = dir_.Write("hang_pilot.yaml", text);
    ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", bad}), {"hang_pilot.yaml", "YAML syntax error"});
  }
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", dir_.Write("two.yaml", "k: v\n--- !a ,\n")}),
                 {"two.yaml:2", "one YAML document"});
  // A command-line value is YAML too, and passes the same check.
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", ok, "--set", "safety.beta=!a ,"}),
                 {"--set", "safety.beta"});
  // Aliases: a cycle overflowed the stack (exit 139); nested lists of aliases expand
  // exponentially. A plain alias still reads.
  std::string laughs = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i) {
    laughs += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) laughs += (k ? ", *a" : "*a") + std::to_string(i - 1);
    laughs += "]\n";
  }
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", dir_.Write("laughs.yaml", laughs)}),
                 {"laughs.yaml", "1000000 YAML nodes"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", dir_.Write("cycle.yaml", "&a [*a, *a]\n")}),
                 {"cycle.yaml", "cycle"});
  const std::string alias = dir_.Write("alias_pilot.yaml",
                                       "type: timeline\ncommands:\n  - {t: 0.5, forward: &v 2.0}\n  - {t: 0.8, forward: *v}\n");
  const Result aliased = RunSkystop({"run", "--world", world_, "--pilot", alias, "--max-time", "1"});
  EXPECT_EQ(aliased.code, 0) << aliased.err;
}

TEST_F(BadAssets, DuplicateKeyInTheSafetyFile) {
  const std::string assets = CopyAssetsWith("beta: 0.3 ", "beta: 0.3\nbeta: 0.9 ");
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_}, {"SKYSTOP_ASSETS=" + assets});
  ExpectBadInput(r, {"safety.yaml", "beta", "twice"});
}

// Numbers on the command line: a negative seed wrapped to 18446744073709551615 (run) or
// ended in "internal error: stoll" (experiment); --max-time nan was accepted; --shard
// 0/99999999999 became 0/1215752191; --trials 5000000 allocated for ever (issue 13).
TEST_F(Cli, CommandLineNumbersAreCheckedAndCapped) {
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--seed", "-1"}), {"--seed", "-1"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "nan"}), {"--max-time", "nan"});
  // A flight is at most an hour of sim time: --max-time 1e308 flew for ever.
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "1e308"}), {"--max-time", "3600"});
  ExpectBadInput(RunWorld(Replace(kWorld, "max_time: 4", "max_time: 1e9")), {"bad_world.yaml:5", "max_time", "3600"});
  const std::string out = dir_.path() + "/never";
  ExpectBadInput(RunSkystop({"experiment", "--seed", "-1", "--trials", "1", "--out", out}), {"--seed"});
  ExpectBadInput(RunSkystop({"experiment", "--shard", "0/99999999999", "--trials", "1", "--out", out}), {"--shard"});
  ExpectBadInput(RunSkystop({"experiment", "--trials", "5000000", "--out", out}), {"--trials", "100000"});
  ExpectBadInput(RunSkystop({"bench", "--seed", "-3"}), {"--seed"});
  EXPECT_FALSE(fs::exists(out));
}

// The obstacle cap holds for the world in all: 40 generators of 20000 trunks each ran for
// minutes (each generator was capped, their sum was not).
TEST_F(Cli, ManyGeneratorsTogetherAreCappedLikeOne) {
  std::string w = std::string(kWorld) + "generators:\n";
  for (int i = 0; i < 3; ++i)
    w += "  - {type: forest, seed: " + std::to_string(i) +
         ", region: {min: [-9, -9], max: [9, 9]}, count: 8000, radius: 0.01, height: 1, min_gap: 0}\n";
  ExpectBadInput(RunWorld(w), {"bad_world.yaml", "generators[2].count", "20000 obstacles in the world"});
}

TEST_F(Cli, StartInsideTheGoalIsRefused) {
  ExpectBadInput(RunWorld(Replace(kWorld, "goal: {position: [8, 6, 1.5], radius: 1.0}",
                                  "goal: {position: [-6, 0.5, 1.5], radius: 1.0}")),
                 {"bad_world.yaml", "goal.radius", "start"});
}

TEST_F(BadAssets, CountsAndResolutionsAreCapped) {
  // grid_spacing 1e-6 made a grid of 10^19 points; the counts ran for minutes.
  for (const auto& [from, to, field] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"grid_spacing: 0.3 ", "grid_spacing: 0.000001 ", "grid_spacing"},
           {"feasibility_samples: 100 ", "feasibility_samples: 2000000000 ", "feasibility_samples"},
           {"limiter_azimuth_bins: 72 ", "limiter_azimuth_bins: 1000000000 ", "limiter_azimuth_bins"}}) {
    SCOPED_TRACE(field);
    const std::string assets = CopyAssetsWith(from, to);
    const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_}, {"SKYSTOP_ASSETS=" + assets});
    ExpectBadInput(r, {"safety.yaml", field});
    fs::remove_all(assets);
  }
}

// A world's name becomes part of file names and CSV / JSON fields: '../../escaped,x' made
// experiment write tracks two levels above --out/tracks; invalid UTF-8 failed in the JSON
// dump after the whole trial had flown (exit 1). Both are refused at load (issue 13).
TEST_F(Cli, WorldAndObstacleNamesThatCannotBeFileNamesAreRefused) {
  ExpectBadInput(RunWorld(Replace(kWorld, "name: hall", "name: \"../../escaped,x\"")),
                 {"bad_world.yaml:1", "'name'", "/"});
  ExpectBadInput(RunWorld(Replace(kWorld, "name: hall", "name: caf\xe9")), {"bad_world.yaml:1", "'name'", "UTF-8"});
  ExpectBadInput(RunWorld(Replace(kWorld, "name: pillar", "name: \"a/b\"")), {"bad_world.yaml", "name"});
  const std::string out = dir_.path() + "/exp";
  const std::string w = dir_.Write("esc.yaml", Replace(kWorld, "name: hall", "name: \"../../escaped,x\""));
  ExpectBadInput(RunSkystop({"experiment", "--worlds", w, "--trials", "1", "--out", out}), {"name"});
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir_.path() + "/escaped,x-1-boxes.dat"));
  // A name with a comma and a non-ASCII letter is fine.
  const Result ok = RunWorld(Replace(kWorld, "name: hall", "name: \"caf\xc3\xa9, nord\""), "ok.yaml");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// Outputs are renamed only over a regular file or nothing: as root, `--video /dev/full`
// replaced the device node with an MP4 (issue 13). A FIFO stands for any special file.
TEST_F(Cli, OutputsNeverReplaceASpecialFile) {
  const std::string fifo = dir_.path() + "/special";
  ASSERT_EQ(::mkfifo((fifo + ".mp4").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((fifo + ".bt").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((fifo + ".png").c_str(), 0644), 0);
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "0.2", "--video", fifo + ".mp4"}),
                 {fifo + ".mp4", "regular file"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--max-time", "0.2", "--map-out", fifo + ".bt"}),
                 {fifo + ".bt", "regular file"});
  ExpectBadInput(RunSkystop({"shot", "--world", world_, "--out", fifo + ".png"}), {fifo + ".png", "regular file"});
  for (const char* ext : {".mp4", ".bt", ".png"}) {
    struct stat st {};
    ASSERT_EQ(::lstat((fifo + ext).c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode)) << ext << " was replaced";
  }
  // Nothing else was left in the directory (no temporaries).
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_.path())) entries += e.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0);
}

// SIGINT stops a run cleanly: an interrupted `run --video` left hidden .X.mp4.part-PID-0.mp4
// and .log files behind (issue 13). Now: exit 130, one line saying what was kept, no file.
TEST_F(Cli, AnInterruptedVideoRunLeavesNothingBehind) {
  const std::string out = dir_.path() + "/video";
  fs::create_directories(out);
  const std::string cmd = "cd " + Quote(out) + " && { " + Quote(SKYSTOP_BINARY) +
                          " run --world forest --pilot operator --quiet --video v.mp4 2>" +
                          Quote(dir_.path() + "/err") + " & pid=$!; sleep 2; kill -INT $pid; wait $pid; }";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130) << Slurp(dir_.path() + "/err");
  EXPECT_NE(Slurp(dir_.path() + "/err").find("interrupted"), std::string::npos);
  int left = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    ++left;
    ADD_FAILURE() << "left " << e.path();
  }
  EXPECT_EQ(left, 0);
}

// Values that hung or broke the simulation (issue 13): an operator lookahead of 1e308 (a
// loop whose step no longer changed its variable), 100000 trunks with min_gap 0 (the
// generator's gap test is quadratic), a vehicle mass of 1e300 (NaN physics, null fields).
TEST_F(Cli, SizesThatHungOrBrokeTheSimulationAreRefused) {
  const std::string op = dir_.Write("op.yaml", "type: operator\nlookahead: 1e308\n");
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", op}), {"op.yaml:2", "lookahead"});
  ExpectBadInput(RunWorld(std::string(kWorld) +
                          "generators:\n  - {type: forest, seed: 1, region: {min: [-9, -9], max: [9, 9]}, "
                          "count: 100000, radius: [0.1, 0.2], height: 5, min_gap: 0}\n"),
                 {"bad_world.yaml", "count", "20000"});
  const std::string assets = dir_.path() + "/assets";
  fs::copy(SKYSTOP_ASSETS_DIR, assets, fs::copy_options::recursive);
  std::ofstream(assets + "/vehicle.yaml", std::ios::app) << "";
  std::string v = Slurp(assets + "/vehicle.yaml");
  v.replace(v.find("\nmass: 1 ") + 1, 7, "mass: 1e300");
  std::ofstream(assets + "/vehicle.yaml", std::ios::binary) << v;
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_}, {"SKYSTOP_ASSETS=" + assets}),
                 {"vehicle.yaml", "mass"});
}

TEST_F(Cli, OutIntoAnUnwritablePathCreatesNothing) {
  ASSERT_FALSE(fs::exists("/proc/x"));
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--out", "/proc/x"}), {"/proc/x", "--out"});
  EXPECT_FALSE(fs::exists("/proc/x"));
  // Below a regular file: also bad input, and nothing appears.
  const std::string file = dir_.Write("a_file", "x");
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--out", file + "/sub"}), {"--out"});
  EXPECT_TRUE(fs::is_regular_file(file));
  EXPECT_FALSE(fs::exists(file + "/sub"));
}

TEST_F(Cli, BadInputWithOutLeavesNoOutputBehind) {
  const std::string out = dir_.path() + "/never";
  const std::string bad = dir_.Write("bad.yaml", Replace(kWorld, "radius: 0.3", "radius: abc"));
  ExpectBadInput(RunSkystop({"run", "--world", bad, "--pilot", pilot_, "--out", out}), {"radius"});
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  EXPECT_FALSE(fs::exists(out + "/trajectory.csv"));
}

// ---------------------------------------------------------------- the summary

void ExpectNumber(const json& j, const char* key) {
  ASSERT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j[key].is_number()) << key << " = " << j[key].dump();
}

void ExpectContractSummary(const json& j) {
  ASSERT_TRUE(j.is_object());
  for (const char* k : {"world", "pilot", "safety", "outcome"}) {
    ASSERT_TRUE(j.contains(k)) << k;
    EXPECT_TRUE(j[k].is_string()) << k;
  }
  ASSERT_TRUE(j.contains("seed"));
  EXPECT_TRUE(j["seed"].is_number_integer());
  const std::string outcome = j["outcome"];
  EXPECT_TRUE(outcome == "success" || outcome == "collision" || outcome == "timeout" ||
              outcome == "out_of_bounds")
      << outcome;
  ASSERT_TRUE(j.contains("collided"));
  ASSERT_TRUE(j["collided"].is_boolean());
  ASSERT_TRUE(j.contains("collision"));
  if (j["collided"].get<bool>()) {
    const json& c = j["collision"];
    ASSERT_TRUE(c.is_object()) << c.dump();
    ExpectNumber(c, "t");
    ASSERT_TRUE(c["position"].is_array());
    ASSERT_EQ(c["position"].size(), 3u);
    for (const auto& x : c["position"]) EXPECT_TRUE(x.is_number());
    EXPECT_TRUE(c["object"].is_string());
    EXPECT_EQ(outcome, "collision");
  } else {
    EXPECT_TRUE(j["collision"].is_null()) << j["collision"].dump();
  }
  for (const char* k : {"time_s", "distance_flown_m", "mean_speed_mps", "max_speed_mps",
                        "mean_obstacle_distance_m", "min_obstacle_distance_m"})
    ExpectNumber(j, k);
  ASSERT_TRUE(j.contains("stops_issued"));
  ASSERT_TRUE(j["stops_issued"].is_number_integer());
  ASSERT_TRUE(j.contains("stops"));
  ASSERT_TRUE(j["stops"].is_array());
  EXPECT_EQ(j["stops_issued"].get<size_t>(), j["stops"].size());
  for (const json& s : j["stops"]) {
    for (const char* k : {"t", "speed_mps", "obstacle_distance_m", "angle_deg", "c_stop"})
      ExpectNumber(s, k);
    ASSERT_TRUE(s["kind"].is_string());
    EXPECT_TRUE(s["kind"] == "escape" || s["kind"] == "fallback") << s["kind"];
    EXPECT_TRUE(s["candidates_tried"].is_number_integer());
    EXPECT_TRUE(s["plan_time_us"].is_number_integer());
  }
}

TEST_F(Cli, JsonPrintsExactlyOneObjectWithTheContractFields) {
  // Safety on, pushing at the pillar: a stop, a timeout.
  const Result on = RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--safety", "on", "--seed",
                         "3", "--json"});
  ASSERT_EQ(on.code, 0) << on.err;
  json j;
  ASSERT_NO_THROW(j = json::parse(on.out)) << "stdout is not one JSON object:\n" << on.out;
  ExpectContractSummary(j);
  EXPECT_EQ(j["world"], "hall");
  EXPECT_EQ(j["pilot"], "timeline");
  EXPECT_EQ(j["safety"], "on");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["outcome"], "timeout");
  EXPECT_GE(j["stops"].size(), 1u);
  EXPECT_EQ(std::count(on.out.begin(), on.out.end(), '\n'), 1) << "one line of JSON expected";
  // Safety off: a collision with the pillar, reported in the contract's shape.
  const Result off = RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--safety", "off", "--json"});
  ASSERT_EQ(off.code, 0) << "a trial that collides still exits 0: " << off.err;
  ASSERT_NO_THROW(j = json::parse(off.out)) << off.out;
  ExpectContractSummary(j);
  EXPECT_EQ(j["outcome"], "collision");
  EXPECT_EQ(j["collision"]["object"], "pillar");
  EXPECT_EQ(j["seed"], 0) << "--seed defaults to 0";
}

TEST_F(Cli, SameSeedTwiceGivesTheSameStdoutButForPlanTime) {
  const std::vector<std::string> args = {"run", "--world", "forest", "--pilot", "operator",
                                         "--seed", "5", "--max-time", "6", "--json"};
  const Result a = RunSkystop(args), b = RunSkystop(args);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const std::regex plan("\"plan_time_us\":[0-9]+");
  EXPECT_EQ(std::regex_replace(a.out, plan, "\"plan_time_us\":0"),
            std::regex_replace(b.out, plan, "\"plan_time_us\":0"));
  // And the human-readable report (the default) is deterministic too, but for plan times.
  const std::vector<std::string> human = {"run", "--world", world_, "--pilot", pilot_, "--seed", "2"};
  const Result c = RunSkystop(human), d = RunSkystop(human);
  ASSERT_EQ(c.code, 0) << c.err;
  const std::regex plan_h("plan +[0-9]+ us");
  EXPECT_EQ(std::regex_replace(c.out, plan_h, "plan us"), std::regex_replace(d.out, plan_h, "plan us"));
  EXPECT_FALSE(c.out.empty());
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
  return f;
}

// interfaces.md section 6: --set changes the behaviour and is recorded in the summary; a bad
// one exits 2 naming it; `skystop params` lists every parameter and writes the files.
TEST_F(Cli, SetOverridesChangeTheTrialAndAreRecorded) {
  const Result plain = RunSkystop({"run", "--world", world_, "--pilot", "operator", "--seed", "2", "--json"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  const Result slow = RunSkystop({"run", "--world", world_, "--pilot", "operator", "--seed", "2", "--json",
                                  "--set", "operator.speed=0.8", "--set", "safety.beta=0.250"});
  ASSERT_EQ(slow.code, 0) << slow.err;
  const json a = json::parse(plain.out), b = json::parse(slow.out);
  EXPECT_EQ(a["overrides"], json::object());
  EXPECT_EQ(b["overrides"], json({{"operator.speed", 0.8}, {"safety.beta", 0.25}}));
  EXPECT_LT(b["max_speed_mps"].get<double>(), a["max_speed_mps"].get<double>()) << "the override took effect";
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--set", "safety.betta=1"}),
                 {"--set safety.betta=1", "did you mean 'beta'"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--set", "sensor.rays=0"}),
                 {"sensor.rays", "an integer in [1, 200000]"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--set", "safety.vehicle_radius=1"}),
                 {"derived"});
  // operator.* needs the operator model.
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--set", "operator.speed=1"}),
                 {"operator.speed", "not the operator model"});
}

// interfaces.md section 6, issue 13: each fault changes the flight the way it says, a fault
// at its off value changes nothing, and the summary records them under `faults`.
TEST_F(Cli, FaultsChangeTheFlightAsTheySayAndAreRecorded) {
  const std::string hover = dir_.Write("hover.yaml", "type: timeline\ncommands:\n  - {t: 0.0}\n");
  auto run = [&](const std::string& pilot, std::vector<std::string> extra) {
    std::vector<std::string> a = {"run", "--world", world_, "--pilot", pilot, "--seed", "3", "--json"};
    a.insert(a.end(), extra.begin(), extra.end());
    const Result r = RunSkystop(a);
    EXPECT_EQ(r.code, 0) << r.err;
    return r.code == 0 ? json::parse(r.out) : json::object();
  };
  auto strip = [](json j) {
    j.erase("faults");
    for (auto& st : j["stops"]) st.erase("plan_time_us");
    return j;
  };
  const json calm = run(hover, {});
  EXPECT_EQ(calm["faults"], json::object());
  // Off values change nothing.
  EXPECT_EQ(strip(run(hover, {"--fault", "wind.speed=0", "--fault", "rotor.efficiency=1"})), strip(calm));
  // Wind pushes a hovering vehicle off its spot (the position loop holds it against the drag).
  const json windy = run(hover, {"--fault", "wind.speed=5"});
  EXPECT_EQ(windy["faults"], json({{"wind.speed", 5}}));
  EXPECT_GT(windy["distance_flown_m"].get<double>(), calm["distance_flown_m"].get<double>() + 0.05);
  // A dead rotor brings it down.
  const json dead = run(hover, {"--fault", "rotor.fail_at=1"});
  EXPECT_TRUE(dead["collided"].get<bool>() || dead["outcome"] == "out_of_bounds") << dead.dump();
  // A pulled-out pad leaves the sticks neutral: the operator stops flying to the goal.
  const json flown = run("operator", {});
  const json unplugged = run("operator", {"--fault", "gamepad.unplug_at=0.5"});
  EXPECT_LT(unplugged["distance_flown_m"].get<double>(), 0.5 * flown["distance_flown_m"].get<double>());
  // (Dropout and latency starving the map: tests/engine/faults_test.cpp.)
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", hover, "--fault", "wind.sped=3"}),
                 {"--fault wind.sped=3", "did you mean 'wind.speed'"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", hover, "--fault", "sensor.dropout=1.5"}),
                 {"sensor.dropout", "[0, 0.99]"});
}

// Issue 14 item 5: the command line helps instead of failing opaquely.
TEST_F(Cli, NamesFlagsVersionAndFormatsHelp) {
  const Result v = RunSkystop({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("skystop 0.", 0), 0u) << v.out;
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--saftey", "on"}), {"did you mean --safety?"});
  ExpectBadInput(RunSkystop({"rnu"}), {"did you mean 'run'?"});
  ExpectBadInput(RunSkystop({"run", "--world", "forrest"}), {"world 'forrest'", "did you mean 'forest'?", "forest, thicket, warehouse"});
  ExpectBadInput(RunSkystop({"run", "--world", "forest", "--pilot", "operatr"}), {"pilot 'operatr'", "did you mean 'operator'?"});
  const Result cased = RunSkystop({"run", "--world", "Forest", "--max-time", "0.2", "--json"});  // --pilot: operator
  ASSERT_EQ(cased.code, 0) << cased.err;
  EXPECT_EQ(json::parse(cased.out)["world"], "forest");
  EXPECT_EQ(json::parse(cased.out)["pilot"], "operator");
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--video", dir_.path() + "/v.avi"}),
                 {"--video", "ending in .mp4", "'.avi'"});
  EXPECT_FALSE(fs::exists(dir_.path() + "/v.avi"));
  // The encoder's settings: refused up front, naming the flag and the choices; nothing written.
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--video", dir_.path() + "/p.mp4",
                             "--x264-preset", "fastest"}),
                 {"--x264-preset", "ultrafast", "placebo", "'fastest'"});
  ExpectBadInput(RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--video", dir_.path() + "/p.mp4",
                             "--crf", "60"}),
                 {"--crf", "0..51", "60"});
  EXPECT_FALSE(fs::exists(dir_.path() + "/p.mp4"));
  ExpectBadInput(RunSkystop({"shot", "--world", world_, "--out", dir_.path() + "/s.jpg"}), {"--out", "ending in .png"});
  ExpectBadInput(RunSkystop({"falsify", "--seed", "-1", "--out", dir_.path() + "/f"}), {"--seed"});
}

// Issue 13: every input that ever crashed or hung a reader (tests/fuzz/regressions), fed to
// the real binary the way a user would: it exits 0 or 2 (never 1, a signal or a hang past
// 10 s, which `timeout` turns into 124), and a refusal names the file.
TEST_F(Cli, EveryRecordedHostileInputIsRefusedOrFlownNeverCrashesOrHangs) {
  const fs::path root = fs::path(SKYSTOP_ASSETS_DIR) / "../tests/fuzz/regressions";
  auto run = [&](const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    std::string cmd;
    for (const auto& e : env) cmd += e + " ";
    cmd += "timeout -k 2 10 " + Quote(SKYSTOP_BINARY);
    for (const auto& a : args) cmd += " " + Quote(a);
    cmd += " >/dev/null 2>" + Quote(dir_.path() + "/hostile.err") + " </dev/null";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  };
  int n = 0;
  auto expect = [&](int code, const std::string& what, const std::string& name) {
    ++n;
    EXPECT_TRUE(code == 0 || code == 2) << what << ": exit " << code << "\n" << Slurp(dir_.path() + "/hostile.err");
    if (code == 2) {
      EXPECT_NE(Slurp(dir_.path() + "/hostile.err").find(name), std::string::npos) << what;
    }
  };
  for (const auto& e : fs::directory_iterator(root / "world")) {
    const std::string f = e.path().string();
    expect(run({"run", "--world", f, "--max-time", "0.5"}), f, e.path().filename().string());
  }
  for (const auto& e : fs::directory_iterator(root / "pilot")) {
    const std::string f = e.path().string();
    expect(run({"run", "--world", world_, "--pilot", f, "--max-time", "0.5"}), f, e.path().filename().string());
  }
  for (const auto& e : fs::directory_iterator(root / "params"))
    for (const char* which : {"vehicle.yaml", "sensor.yaml", "safety.yaml"}) {
      const std::string assets = dir_.path() + "/hostile_assets";
      fs::remove_all(assets);
      fs::copy(SKYSTOP_ASSETS_DIR, assets, fs::copy_options::recursive);
      fs::copy_file(e.path(), assets + "/" + which, fs::copy_options::overwrite_existing);
      expect(run({"run", "--world", world_, "--pilot", pilot_, "--max-time", "0.5"}, {"SKYSTOP_ASSETS=" + Quote(assets)}),
             e.path().string() + " as " + which, which);
    }
  EXPECT_GE(n, 10);
}

TEST_F(Cli, ParamsListsEveryParameterAndWritesTheShippedFiles) {
  const Result r = RunSkystop({"params"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"vehicle.mass", "vehicle.control.max_tilt_deg", "sensor.rays", "safety.beta",
                           "safety.w1", "safety.vehicle_radius", "operator.lookahead"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  const std::string out = dir_.path() + "/written";
  ASSERT_EQ(RunSkystop({"params", "--write", out}).code, 0);
  EXPECT_EQ(Slurp(out + "/safety.yaml"), Slurp(std::string(SKYSTOP_ASSETS_DIR) + "/safety.yaml"));
  EXPECT_EQ(Slurp(out + "/operator.yaml"), Slurp(std::string(SKYSTOP_ASSETS_DIR) + "/pilots/operator.yaml"));
}

TEST_F(Cli, RunOutOverARunRefusesUnlessForce) {
  const std::string out = dir_.path() + "/r";
  const std::vector<std::string> args = {"run", "--world", world_, "--pilot", pilot_, "--out", out};
  ASSERT_EQ(RunSkystop(args).code, 0);
  ExpectBadInput(RunSkystop(args), {"--out", "already holds a run"});
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  EXPECT_EQ(RunSkystop(forced).code, 0);
}

TEST_F(Cli, OutWritesSummaryAndTrajectory) {
  const std::string out = dir_.path() + "/results/run1";  // not there yet
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", pilot_, "--seed", "1", "--out", out, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  // summary.json: the contract's summary, the same trial as stdout's.
  json file, printed;
  ASSERT_NO_THROW(file = json::parse(Slurp(out + "/summary.json")));
  ASSERT_NO_THROW(printed = json::parse(r.out));
  ExpectContractSummary(file);
  for (auto* j : {&file, &printed})
    for (auto& s : (*j)["stops"]) s.erase("plan_time_us");
  EXPECT_EQ(file, printed);
  // trajectory.csv: the contract's columns first, rows at most 0.02 s apart, to the end.
  std::ifstream csv(out + "/trajectory.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::vector<std::string> header = Split(line);
  const std::vector<std::string> want = {"t", "x", "y", "z", "vx", "vy", "vz", "yaw",
                                         "safety_state", "c_stop_min"};
  ASSERT_GE(header.size(), want.size());
  EXPECT_TRUE(std::equal(want.begin(), want.end(), header.begin())) << line;
  double prev_t = -1, last_t = 0;
  long rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = Split(line);
    ASSERT_EQ(f.size(), header.size()) << "row " << rows << ": " << line;
    const double t = std::stod(f[0]);
    if (prev_t >= 0) {
      ASSERT_GT(t, prev_t) << "row " << rows;
      ASSERT_LE(t - prev_t, 0.02 + 1e-6) << "row " << rows;
    } else {
      EXPECT_NEAR(t, 0.0, 1e-9) << "the first row is the start";
    }
    for (int k = 1; k < 8; ++k) ASSERT_NO_THROW((void)std::stod(f[k])) << f[k];
    EXPECT_TRUE(f[8] == "monitoring" || f[8] == "stopping" || f[8] == "holding") << f[8];
    prev_t = last_t = t;
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_NEAR(last_t, file["time_s"].get<double>(), 1e-3) << "the last row is the end";
  // Nothing half-written is left behind.
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n == "summary.json" || n == "trajectory.csv" || n == "manifest.json") << "stray file " << n;
  }
}

// The shared contract's own world and pilot (SKYSTOP_CONTRACT_DIR): straight into the box
// collides without safety and not with it, and both summaries have the contract's shape.
TEST(ContractWorld, StraightIntoTheBoxCollidesOnlyWithoutSafety) {
  const std::string world = std::string(SKYSTOP_CONTRACT_DIR) + "/worlds/box-hall.yaml";
  const std::string pilot = std::string(SKYSTOP_CONTRACT_DIR) + "/pilots/straight.yaml";
  if (!fs::exists(world) || !fs::exists(pilot)) GTEST_SKIP() << "no contract dir";
  for (const std::string safety : {"off", "on"}) {
    SCOPED_TRACE(safety);
    const Result r = RunSkystop({"run", "--world", world, "--pilot", pilot, "--safety", safety,
                                 "--seed", "4", "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    json j;
    ASSERT_NO_THROW(j = json::parse(r.out)) << r.out;
    ExpectContractSummary(j);
    if (safety == "off") {
      EXPECT_EQ(j["outcome"], "collision");
    } else {
      EXPECT_FALSE(j["collided"].get<bool>()) << j.dump();
      EXPECT_GE(j["stops_issued"].get<int>(), 1);
    }
  }
}

// ---------------------------------------------------------------- help

TEST(Help, TopLevelAndRunHelpExitZeroWithText) {
  const Result top = RunSkystop({"--help"});
  EXPECT_EQ(top.code, 0) << top.err;
  EXPECT_NE(top.out.find("run"), std::string::npos) << top.out;
  const Result run = RunSkystop({"run", "--help"});
  EXPECT_EQ(run.code, 0) << run.err;
  for (const char* flag : {"--world", "--pilot", "--safety", "--seed", "--max-time", "--out", "--json"})
    EXPECT_NE(run.out.find(flag), std::string::npos) << flag << " missing from run --help";
  const Result exp = RunSkystop({"experiment", "--help"});
  EXPECT_EQ(exp.code, 0) << exp.err;
  EXPECT_FALSE(exp.out.empty());
}

TEST(Help, NoSubcommandIsBadInput) {
  const Result r = RunSkystop({});
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(r.err.empty());
}

}  // namespace

#include <thread>

#include "engine/errors.h"

namespace {

// Seen in CI: the two safety modes of an experiment's first cell write the same obstacle
// tables (tracks/W-S-circles.dat) from two threads; with one temporary name per process,
// one thread's rename took the other's file away and the run died "cannot write". Many
// threads writing one path must all succeed, leave a whole file of one of them and no
// temporary behind.
TEST(WriteFileAtomic, ParallelWritersOfOnePathAllSucceedAndLeaveOneWholeFile) {
  skystop_test::TempDir d;
  const std::string path = d.path() + "/same.dat";
  std::vector<std::string> contents;
  for (int t = 0; t < 8; ++t) contents.push_back(std::string(20000 + t, static_cast<char>('a' + t)));
  std::vector<std::string> errors(contents.size());
  std::vector<std::thread> pool;
  for (size_t t = 0; t < contents.size(); ++t)
    pool.emplace_back([&, t] {
      for (int k = 0; k < 200; ++k) {
        try {
          skystop::WriteFileAtomic(path, contents[t]);
        } catch (const std::exception& e) {
          errors[t] = e.what();
        }
      }
    });
  for (auto& th : pool) th.join();
  for (const auto& e : errors) EXPECT_EQ(e, "");
  const std::string got = skystop_test::Slurp(path);
  EXPECT_NE(std::find(contents.begin(), contents.end(), got), contents.end()) << "a torn file of " << got.size();
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(d.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "a temporary was left behind";
}

}  // namespace

TEST(FirstInvalidUtf8, FindsTheFirstBadByteAndAcceptsEveryValidForm) {
  using skystop::FirstInvalidUtf8;
  const size_t ok = std::string::npos;
  EXPECT_EQ(FirstInvalidUtf8("plain ascii, tabs\tand\nlines"), ok);
  EXPECT_EQ(FirstInvalidUtf8("β = 0.3, C\u2082, \U0001F681"), ok);  // 2, 3 and 4 byte forms
  EXPECT_EQ(FirstInvalidUtf8("ab\xff"), 2u);                           // never a lead byte
  EXPECT_EQ(FirstInvalidUtf8("a\x80"), 1u);                            // a lone continuation
  EXPECT_EQ(FirstInvalidUtf8("a\xce"), 1u);                            // cut at the end
  EXPECT_EQ(FirstInvalidUtf8("a\xce" "b"), 1u);                        // cut by ASCII
  EXPECT_EQ(FirstInvalidUtf8("\xc0\x80"), 0u);                         // overlong NUL
  EXPECT_EQ(FirstInvalidUtf8("x\xe0\x80\xaf"), 1u);                    // overlong '/'
  EXPECT_EQ(FirstInvalidUtf8("\xed\xa0\x80"), 0u);                     // a surrogate
  EXPECT_EQ(FirstInvalidUtf8("\xf4\x90\x80\x80"), 0u);                 // beyond U+10FFFF
  EXPECT_EQ(skystop::LineOf("a\nb\nc", 4), 3);
}

// ---------------------------------------------------------------- videos of stops

namespace video_windows {

using namespace skystop_test;
namespace fs = std::filesystem;

size_t Frames(const std::string& dir) {
  size_t n = 0;
  if (!fs::is_directory(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
  return n;
}

std::string StripPlanTimes(const std::string& s) { return std::regex_replace(s, std::regex("\"plan_time_us\": ?[0-9]+"), ""); }

// --around-stops renders only what lies round the stops (from S before each to S after its
// hand-back), flies the same trial as without it, and --from/--to cut a window; a trial with
// no stops, or a bad window, exits 2 and leaves nothing behind.
TEST(VideoWindows, AroundStopsRendersOnlyTheStopsAndFromToCutsAWindow) {
  TempDir d;
  const std::vector<std::string> trial = {"run", "--world", "forest", "--safety", "on", "--seed", "1"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = trial;
    a.insert(a.end(), extra.begin(), extra.end());
    return RunSkystop(a);
  };
  const Result plain = with({"--json"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  const nlohmann::json j = nlohmann::json::parse(plain.out);
  ASSERT_GE(j["stops"].size(), 2u);
  // The frames a 5 fps capture takes inside the merged windows, and the 3 held at the end.
  const double fps = 5, s = 1.0;
  std::vector<std::pair<double, double>> w;
  for (const auto& st : j["stops"]) {
    const auto& c = st["cost"];
    const double a = st["t"].get<double>() - s;
    const double b = st["t"].get<double>() + c["stop_s"].get<double>() + c["await_neutral_s"].get<double>() +
                     c["recovery_s"].get<double>() + c["refused_s"].get<double>() + s;
    if (!w.empty() && a <= w.back().second) w.back().second = std::max(w.back().second, b);
    else w.push_back({a, b});
  }
  long want = 0;
  for (int k = 0; k / fps <= j["time_s"].get<double>(); ++k)
    for (const auto& x : w) want += k / fps >= x.first && k / fps <= x.second;
  const Result r = with({"--json", "--frames", d.path() + "/around", "--fps", "5", "--size", "160x90",
                         "--around-stops", "1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(StripPlanTimes(r.out), StripPlanTimes(plain.out)) << "the video's first flight changed the trial";
  const long got = static_cast<long>(Frames(d.path() + "/around"));
  EXPECT_NEAR(got, want + 3, 2.0 * static_cast<double>(w.size()) + 1) << w.size() << " windows";
  EXPECT_LT(got, 0.7 * j["time_s"].get<double>() * fps);  // not the whole flight

  const Result cut = with({"--frames", d.path() + "/cut", "--fps", "5", "--size", "160x90", "--from", "10", "--to",
                           "12", "--quiet"});
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NEAR(static_cast<double>(Frames(d.path() + "/cut")), 11 + 3, 1);

  Result bad = RunSkystop({"run", "--world", "forest", "--safety", "off", "--seed", "1", "--video",
                           d.path() + "/none.mp4", "--around-stops", "1", "--quiet"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--around-stops: the trial has no safety stops"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d.path() + "/none.mp4"));
  bad = with({"--video", d.path() + "/w.mp4", "--from", "5", "--to", "4"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--to:"), std::string::npos) << bad.err;
  bad = with({"--video", d.path() + "/w.mp4", "--top-window", "-3"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--top-window:"), std::string::npos) << bad.err;
  bad = with({"--video", d.path() + "/w.mp4", "--camera", "sideways"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("follow, close, fpv, fpv-level or top"), std::string::npos) << bad.err;
  for (const auto& e : fs::directory_iterator(d.path())) EXPECT_NE(e.path().extension(), ".mp4") << e.path();
}

}  // namespace video_windows

namespace bench_capture {

using namespace skystop_test;

// `skystop bench --capture`: the capture figures and their parts in one run, as ratios next
// to their limit (no time is asserted: the figures are the machine's).
TEST(BenchCapture, PrintsCaptureRenderOnlyEncodeOnlyAndTheRatios) {
  const Result r = RunSkystop({"bench", "--trials", "1", "--capture", "--capture-seconds", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* want : {"offscreen capture", "render only", "encode only", "render / capture", "640x480",
                           "1280x720", "whole trial with safety on / physics + control alone",
                           "map update / the raycasts it integrates"})
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  const std::regex row("1280x720 +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+)x \\(1x\\) +([0-9.]+)x \\(1x\\)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, row)) << r.out;
  const double capture = std::stod(m[1]), render = std::stod(m[2]), encode = std::stod(m[3]);
  EXPECT_GT(capture, 0);
  EXPECT_NEAR(std::stod(m[4]), render / capture, 0.01 + 0.01 * render / capture);
  EXPECT_NEAR(std::stod(m[5]), encode / capture, 0.01 + 0.01 * encode / capture);
  EXPECT_NE(r.out.find("offscreen capture (1 s of the bench trial"), std::string::npos) << r.out;
}

TEST(BenchPlans, ReplaysTheStopsOfRealTrialsInBothArenasWithTheirPhases) {
  const Result r = RunSkystop({"bench", "--trials", "1", "--plans", "1", "--seed", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("stop plans of real trials"), std::string::npos) << r.out;
  for (const char* arena : {"forest", "warehouse"}) {
    // arena, stops, median, p99, worst of the median replays; p99 and worst of the first.
    const std::regex row(std::string("\\n  ") + arena + " +([0-9]+) +([0-9]+) +([0-9]+) +([0-9]+) +([0-9]+) +([0-9]+)\\n");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.out, m, row)) << arena << "\n" << r.out;
    EXPECT_GT(std::stoi(m[1]), 0) << arena << ": the operator stops in every arena";
    EXPECT_LE(std::stod(m[2]), std::stod(m[3]));
    EXPECT_LE(std::stod(m[3]), std::stod(m[4]));
    // The phases follow the arena's row; the candidates' phases and the fallback are there.
    const std::string after = m.suffix();
    for (const char* phase : {"local obstacle set", "escape grid + map queries", "sampling",
                              "candidates: duration + feasibility", "candidates: collision checks",
                              "fallback", "rest of the step"})
      EXPECT_NE(after.find(phase), std::string::npos) << arena << ": " << phase;
  }
  // The same stops as a run of that trial reports.
  const Result run = RunSkystop({"run", "--world", "forest", "--safety", "on", "--seed", "3", "--json"});
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  const std::regex forest("\\n  forest +([0-9]+) ");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, forest));
  EXPECT_EQ(std::stoul(m[1]), j["stops"].size());
}

}  // namespace bench_capture

// ---------------------------------------------------------------- issue 26, the smaller items

namespace issue26 {

using skystop_test::ExpectBadInput;
using skystop_test::Result;
using skystop_test::RunSkystop;
using skystop_test::Slurp;
using skystop_test::TempDir;

// A near-miss of a real flag, under every subcommand (main's one handler): exit 2, one line
// naming the unknown flag and the flag meant, never CLI11's "not expected: off --saftey".
TEST(UnknownFlag, EverySubcommandNamesItAndSuggestsTheRealOne) {
  const std::vector<std::vector<std::string>> cases = {
      {"run", "--saftey", "--safety"},         {"experiment", "--saftey", "--safety"},
      {"report", "--froce", "--force"},        {"falsify", "--famlies", "--families"},
      {"shot", "--wrold", "--world"},          {"bench", "--trails", "--trials"},
      {"play", "--saftey", "--safety"},        {"replay", "--cmaera", "--camera"},
      {"sessions", "--opreator", "--operator"}, {"params", "--secton", "--section"},
      {"gamepad", "--calibarte", "--calibrate"}};
  // Every subcommand the binary lists has its case (a new one must answer the same way).
  const Result top = RunSkystop({"--help"});
  std::istringstream lines(top.out.substr(top.out.find("Subcommands:")));
  std::set<std::string> listed, covered;
  for (std::string l; std::getline(lines, l) && !(l.empty() && !listed.empty());)
    if (l.rfind("  ", 0) == 0 && l.size() > 2 && l[2] != ' ') listed.insert(l.substr(2, l.find(' ', 2) - 2));
  for (const auto& c : cases) covered.insert(c[0]);
  EXPECT_EQ(listed, covered);
  for (const auto& c : cases) {
    const Result r = RunSkystop({c[0], c[1], "off", "--out", "/nonexistent/x"});
    ExpectBadInput(r, {"skystop " + c[0] + ": unknown flag " + c[1], "did you mean " + c[2] + "?"});
    EXPECT_EQ(r.err.find("not expected"), std::string::npos) << r.err;
  }
  // The same with the value joined by '=', and a flag close to none.
  ExpectBadInput(RunSkystop({"run", "--world", "forest", "--saftey=off"}), {"unknown flag --saftey;", "--safety?"});
  const Result far = RunSkystop({"run", "--world", "forest", "--zzzzzzzz", "1"});
  ExpectBadInput(far, {"skystop run: unknown flag --zzzzzzzz", "skystop run --help"});
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << far.err;
}

// The human summary of `run` lists the --set and --fault in force (and says when there are none).
TEST(RunSummary, ListsTheOverridesAndFaultsInForce) {
  TempDir d;
  const std::string world = d.Write("hall.yaml", skystop_test::kHallWorld);
  const Result plain = RunSkystop({"run", "--world", world, "--max-time", "0.5"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_NE(plain.out.find("\n  overrides         none (the shipped parameters)\n"), std::string::npos) << plain.out;
  EXPECT_NE(plain.out.find("\n  faults            none\n"), std::string::npos) << plain.out;
  const Result set = RunSkystop({"run", "--world", world, "--max-time", "0.5", "--set", "safety.beta=0.25",
                                 "--set", "operator.speed=1.5", "--fault", "wind.speed=1", "--fault",
                                 "sensor.dropout=0.2"});
  ASSERT_EQ(set.code, 0) << set.err;
  EXPECT_NE(set.out.find("\n  overrides         safety.beta=0.25, operator.speed=1.5\n"), std::string::npos)
      << set.out;
  EXPECT_NE(set.out.find("\n  faults            wind.speed=1, sensor.dropout=0.2\n"), std::string::npos) << set.out;
}

/// The section of docs page `page` that starts at the line `heading`, up to the next heading
/// of its level or a higher one outside a code block ("" when the heading is not there).
std::string DocSection(const std::string& page, const std::string& heading) {
  std::istringstream doc(Slurp(std::string(SKYSTOP_ASSETS_DIR) + "/../docs/" + page));
  const size_t level = heading.find(' ');  // "## Pilot files": 2
  std::string section;
  bool in = false, fenced = false;
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    const size_t hashes = line.find_first_not_of('#');
    const bool is_heading = !fenced && hashes != std::string::npos && hashes > 0 && line[hashes] == ' ';
    if (in && is_heading && hashes <= level) break;
    if (line == heading) in = true;
    if (in) section += line + "\n";
  }
  return section;
}

// The file formats page documents the waypoints pilot's keys with a file that flies.
TEST(FormatsDoc, TheWaypointsPilotsKeysAreDocumentedByAnExampleThatFlies) {
  const std::string section = DocSection("formats.md", "## Pilot files (interfaces.md section 3)");
  ASSERT_FALSE(section.empty());
  const size_t at = section.find("```yaml\ntype: waypoints\n");
  ASSERT_NE(at, std::string::npos) << "no waypoints example in the pilot section";
  const size_t end = section.find("```\n", at + 8);
  const std::string yaml = section.substr(at + 8, end - at - 8);
  for (const char* key : {"\nspeed:", "\ntolerance:", "\nwaypoints:"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key << " not in the example:\n" << yaml;
  TempDir d;
  const Result r = RunSkystop({"run", "--world", "forest", "--pilot", d.Write("wp.yaml", yaml), "--max-time", "2",
                               "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pilot"], "waypoints");
  EXPECT_GT(j["distance_flown_m"].get<double>(), 1.0) << "it flies at the first waypoint";
}

/// The value column of `skystop params` for one parameter.
std::string ParamsValue(const std::string& out, const std::string& name) {
  std::istringstream lines(out);
  for (std::string l; std::getline(lines, l);) {
    std::istringstream f(l);
    std::string n, a, b;
    f >> n >> a >> b;
    if (n == name) return std::isdigit(static_cast<unsigned char>(a[0])) ? a : b;  // unit "" or not
  }
  return "";
}

// The vehicle radius is one value: `skystop params` gives the derived one (arm_length +
// rotor_radius), in the text the falsify report gives it (it said 0.155 against 0.153).
TEST(VehicleRadius, ParamsAndTheFalsifyReportGiveTheOneDerivedValue) {
  const Result p = RunSkystop({"params"});
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string radius = ParamsValue(p.out, "safety.vehicle_radius");
  ASSERT_FALSE(radius.empty()) << p.out;
  EXPECT_DOUBLE_EQ(std::stod(radius), std::stod(ParamsValue(p.out, "vehicle.arm_length")) +
                                          std::stod(ParamsValue(p.out, "vehicle.rotor_radius")));
  TempDir d;
  const Result f = RunSkystop({"falsify", "--trials", "2", "--families", "pole", "--quiet", "--out", d.path() + "/f"});
  ASSERT_EQ(f.code, 0) << f.err;
  const std::string md = Slurp(d.path() + "/f/report.md");
  EXPECT_NE(md.find("the X reaches " + radius + " m"), std::string::npos) << radius << "\n" << md;
  // A longer arm moves it, from the same one place.
  const Result g = RunSkystop({"falsify", "--trials", "2", "--families", "pole", "--quiet", "--set",
                               "vehicle.arm_length=0.1", "--out", d.path() + "/g"});
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(Slurp(d.path() + "/g/report.md").find("the X reaches 0.1635 m"), std::string::npos);
}

}  // namespace issue26
