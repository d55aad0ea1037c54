// Issue 13's acceptance, replayed: a hostile tester's corpus, made here from the repository's
// own inputs by seeded mutation (so it is the same corpus on every machine), fed to the real
// binary the way a user would. For every mutant of every input kind (world, pilot, parameter
// files, a recorded session, an experiment directory) and every extreme command-line value:
//   - it exits 0 or 2: never 1 (an internal error), a signal, or a hang past 10 s;
//   - it stays under 3 GB of address space (a blow-up fails its allocation and shows as 1);
//   - a refusal (2) is one line naming the file (and its line, for text files) or the flag;
//   - a refused run leaves its --out absent, and no run leaves a temporary behind.
#include "tests/app/cli_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <string>
#include <vector>

namespace {

using namespace skystop_test;

// The CLI suites' hall, with a forest generator (so generator fields are mutated too).
const std::string kWorld = std::string(kHallWorld) +
                           "generators:\n"
                           "  - {type: forest, seed: 3, region: {min: [-4, -8], max: [6, 8]}, count: 6, radius: [0.15, 0.25],\n"
                           "     height: 4, min_gap: 1.0, keep_clear: {points: [[-6, 0], [8, 6]], radius: 1.5}}\n";

const char* kPilot =
    "type: timeline\n"
    "commands:\n"
    "  - {t: 0.0}\n"
    "  - {t: 0.2, forward: 2.0, left: 0.5, up: 0.1, yaw_rate_deg: 10}\n";

// Values a hostile tester puts where a number was.
const std::vector<std::string> kNumbers = {"-1",   "0",   "1e308", "-1e308", ".nan",        ".inf", "1e-300",
                                           "nan",  "inf", "99999999999999999999", "0x10", "1e9", "-0", "2147483648"};
// And text a hostile tester inserts anywhere.
const std::vector<std::string> kSnippets = {",",     "}",         "{",    "]",     "[[[[[[[[",   "&a [*a]",  "!x ,",
                                            "\x01",  "\xff\xfe",  "\t",   ": :",   "- - - -",    "\"",       "'",
                                            "|--",   "? ",        "---\n", "#",    "\r",         "../../x",  "\xc3"};

std::string Mutate(const std::string& text, std::mt19937_64& rng) {
  std::string s = text;
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % std::max<size_t>(1, n)); };
  std::vector<std::pair<size_t, size_t>> numbers;
  static const std::regex kNum(R"(-?\d+(\.\d+)?([eE][-+]?\d+)?)");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), kNum); it != std::sregex_iterator(); ++it)
    numbers.emplace_back(it->position(), it->length());
  std::vector<size_t> lines = {0};
  for (size_t i = 0; i < s.size(); ++i)
    if (s[i] == '\n' && i + 1 < s.size()) lines.push_back(i + 1);
  auto line_end = [&](size_t at) {
    const size_t e = s.find('\n', at);
    return e == std::string::npos ? s.size() : e + 1;
  };
  const int rounds = 1 + static_cast<int>(pick(3));
  for (int r = 0; r < rounds; ++r) {
    switch (pick(7)) {
      case 0:
      case 1:  // a number made extreme (the commonest attack, so twice the weight)
        if (!numbers.empty()) {
          const auto [at, len] = numbers[pick(numbers.size())];
          if (at + len <= s.size()) s.replace(at, len, kNumbers[pick(kNumbers.size())]);
        }
        break;
      case 2: {  // a line deleted
        const size_t at = lines[pick(lines.size())];
        if (at < s.size()) s.erase(at, line_end(at) - at);
        break;
      }
      case 3: {  // a line given twice
        const size_t at = lines[pick(lines.size())];
        if (at < s.size()) s.insert(at, s.substr(at, line_end(at) - at));
        break;
      }
      case 4:  // the file cut short
        s.resize(pick(s.size() + 1));
        break;
      case 5:  // hostile text inserted
        s.insert(pick(s.size() + 1), kSnippets[pick(kSnippets.size())]);
        break;
      case 6:  // a byte flipped
        if (!s.empty()) s[pick(s.size())] = static_cast<char>(rng() & 0xff);
        break;
    }
    numbers.clear();
    lines = {0};
    for (size_t i = 0; i < s.size(); ++i)
      if (s[i] == '\n' && i + 1 < s.size()) lines.push_back(i + 1);
    for (auto it = std::sregex_iterator(s.begin(), s.end(), kNum); it != std::sregex_iterator(); ++it)
      numbers.emplace_back(it->position(), it->length());
  }
  return s;
}

class Hostile : public ::testing::Test {
 protected:
  struct Outcome {
    int code;
    std::string err;
  };

  // Runs the binary in `cwd` under a 10 s timeout and a 3 GB address-space limit.
  Outcome Run(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    std::string cmd = "cd " + Quote(scratch_) + " && ulimit -v 3000000 && ";
    for (const auto& e : env) cmd += e + " ";
    cmd += "timeout -k 2 10 " + Quote(SKYSTOP_BINARY);
    for (const auto& a : args) cmd += " " + Quote(a);
    cmd += " >/dev/null 2>" + Quote(dir_.path() + "/err") + " </dev/null";
    const int st = std::system(("bash -c " + Quote(cmd)).c_str());
    ++runs_;
    return {WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0), Slurp(dir_.path() + "/err")};
  }

  // The acceptance of one run: `names` must all appear in a refusal; `out` (if given) must
  // not exist after one; nothing named like a temporary may be left in the scratch dir.
  void Expect(const Outcome& o, const std::string& what, const std::vector<std::string>& names,
              const std::string& out = "", const std::string& mutant = "") {
    const std::string shown = what + (mutant.empty() ? "" : "\n--- the mutant:\n" + mutant.substr(0, 600));
    EXPECT_TRUE(o.code == 0 || o.code == 2) << shown << "\nexit " << o.code << ": " << o.err;
    if (o.code == 2) {
      ++refused_;
      for (const auto& n : names) {
        EXPECT_NE(o.err.find(n), std::string::npos) << shown << "\n" << o.err;
      }
      EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << "one message, one line: " << shown << "\n" << o.err;
      if (!out.empty()) {
        EXPECT_FALSE(fs::exists(out)) << "a refused run wrote " << out << ": " << shown;
      }
    }
    for (const auto& e : fs::recursive_directory_iterator(scratch_)) {
      const std::string n = e.path().filename().string();
      if (n.find(".tmp.") != std::string::npos || n.find(".part") != std::string::npos) {
        ADD_FAILURE() << "a temporary left behind: " << e.path() << " after " << shown;
      }
    }
  }

  void SetUp() override {
    scratch_ = dir_.path() + "/scratch";
    fs::create_directories(scratch_);
  }
  // A fresh output path in the scratch dir (so leftovers are seen).
  std::string Out() {
    const std::string o = scratch_ + "/out" + std::to_string(runs_);
    fs::remove_all(o);
    return o;
  }

  TempDir dir_;
  std::string scratch_;
  int runs_ = 0, refused_ = 0;
};

std::string FileText(const std::string& path) { return Slurp(path); }

TEST_F(Hostile, MutatedWorldsAndPilotsAreFlownOrRefusedNamingFileAndLine) {
  std::mt19937_64 rng(13);
  const std::string root = std::string(SKYSTOP_ASSETS_DIR) + "/..";
  const std::vector<std::string> worlds = {kWorld, FileText(root + "/worlds/forest.yaml"),
                                           FileText(root + "/worlds/warehouse.yaml"),
                                           FileText(root + "/worlds/thicket.yaml")};
  const std::vector<std::string> pilots = {kPilot, FileText(root + "/assets/pilots/operator.yaml"),
                                           FileText(root + "/assets/pilots/careful.yaml"),
                                           "type: waypoints\nspeed: 1.5\ntolerance: 0.5\n"
                                           "waypoints: [[-6, 0, 1.5], [0, 3, 2], [8, 6, 1.5]]\n"};
  const std::string world = dir_.Write("world.yaml", kWorld);
  const std::string pilot = dir_.Write("pilot.yaml", kPilot);
  for (int k = 0; k < 90; ++k) {
    const std::string m = Mutate(worlds[k % worlds.size()], rng);
    const std::string f = dir_.Write("mutant_world.yaml", m);
    const std::string out = Out();
    Expect(Run({"run", "--world", f, "--pilot", pilot, "--max-time", "0.3", "--out", out}),
           "world mutant " + std::to_string(k), {"mutant_world.yaml:"}, out, m);
  }
  for (int k = 0; k < 90; ++k) {
    const std::string m = Mutate(pilots[k % pilots.size()], rng);
    const std::string f = dir_.Write("mutant_pilot.yaml", m);
    const std::string out = Out();
    Expect(Run({"run", "--world", world, "--pilot", f, "--max-time", "0.3", "--out", out}),
           "pilot mutant " + std::to_string(k), {"mutant_pilot.yaml:"}, out, m);
  }
  EXPECT_GT(refused_, 60) << "the mutations must mostly be caught, or they test nothing";
  EXPECT_LT(refused_, runs_) << "some mutants are valid and must fly";
}

TEST_F(Hostile, MutatedParameterFilesAreRefusedNamingFileLineAndField) {
  std::mt19937_64 rng(17);
  const std::string world = dir_.Write("world.yaml", kWorld);
  const std::string pilot = dir_.Write("pilot.yaml", kPilot);
  const std::string assets = dir_.path() + "/assets";
  for (int k = 0; k < 60; ++k) {
    const std::string which = std::vector<std::string>{"vehicle.yaml", "sensor.yaml", "safety.yaml"}[k % 3];
    fs::remove_all(assets);
    fs::copy(SKYSTOP_ASSETS_DIR, assets, fs::copy_options::recursive);
    const std::string m = Mutate(Slurp(assets + "/" + which), rng);
    std::ofstream(assets + "/" + which, std::ios::binary) << m;
    const std::string out = Out();
    Expect(Run({"run", "--world", world, "--pilot", pilot, "--max-time", "0.3", "--out", out},
               {"SKYSTOP_ASSETS=" + Quote(assets)}),
           which + " mutant " + std::to_string(k), {which + ":"}, out, m);
  }
  EXPECT_GT(refused_, 20);
}

TEST_F(Hostile, MutatedExperimentDirectoriesAreReportedOrRefusedNamingFileAndLine) {
  const std::string world = dir_.Write("lane.yaml", kWorld);
  const std::string exp = dir_.path() + "/exp";
  const Result made = RunSkystop({"experiment", "--worlds", world, "--trials", "2", "--safety", "off,on,brake",
                                  "--seed", "5", "--jobs", "2", "--quiet", "--out", exp});
  ASSERT_EQ(made.code, 0) << made.err;
  std::mt19937_64 rng(19);
  const std::string copy = scratch_ + "/exp";
  for (int k = 0; k < 60; ++k) {
    const std::string which = std::vector<std::string>{"trials.csv", "stops.csv", "experiment.json"}[k % 3];
    fs::remove_all(copy);
    fs::copy(exp, copy, fs::copy_options::recursive);
    const std::string m = Mutate(Slurp(exp + "/" + which), rng);
    std::ofstream(copy + "/" + which, std::ios::binary) << m;
    const std::string out = Out();
    Expect(Run({"report", copy, "--out", out}), which + " mutant " + std::to_string(k), {which}, out, m);
  }
  EXPECT_GT(refused_, 20);
}

// A session recorded by the game (offscreen), its files mutated: replay re-flies it or
// refuses it naming the file, and never writes into the session.
TEST_F(Hostile, MutatedSessionsAreReplayedOrRefusedNamingTheFile) {
  const std::string script = dir_.Write("s.csv", "0.1,confirm\n3.2,forward,0.8\n5.0,cancel\n5.1,quit\n");
  const std::string xdg = dir_.path() + "/xdg";
  const Result rec = RunSkystop({"play", "--script", script, "--size", "96x54", "--operator", "eve", "--world",
                                 "warehouse", "--seed", "2"},
                                {"XDG_DATA_HOME=" + xdg, "SDL_VIDEODRIVER=offscreen"});
  if (rec.code == 1 && rec.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << rec.err;
  ASSERT_EQ(rec.code, 0) << rec.err;
  std::string session;
  for (const auto& e : fs::directory_iterator(xdg + "/skystop/sessions/eve")) session = e.path().string();
  ASSERT_FALSE(session.empty());
  std::mt19937_64 rng(23);
  const std::string copy = scratch_ + "/session";
  for (int k = 0; k < 40; ++k) {
    const std::string which = std::vector<std::string>{"session.json", "inputs.csv"}[k % 2];
    fs::remove_all(copy);
    fs::copy(session, copy, fs::copy_options::recursive);
    const std::string m = Mutate(Slurp(session + "/" + which), rng);
    std::ofstream(copy + "/" + which, std::ios::binary) << m;
    Expect(Run({"replay", copy, "--quiet"}), which + " mutant " + std::to_string(k), {which}, "", m);
    EXPECT_EQ(Slurp(copy + "/" + which), m) << "replay changed the session's " << which;
  }
  EXPECT_GT(refused_, 15);
}

// Every numeric and list flag of the flying commands at the values a tester tries first.
TEST_F(Hostile, ExtremeCommandLineValuesAreRefusedNamingTheFlag) {
  const std::string world = dir_.Write("world.yaml", kWorld);
  const std::string pilot = dir_.Write("pilot.yaml", kPilot);
  const std::vector<std::string> values = {"-1", "0", "1e308", "nan", "inf", "", "99999999999999999999",
                                           "1/0", "x", "-0", "0x10", " 1", "1,2", "1000000"};
  const std::vector<std::pair<std::vector<std::string>, std::string>> flags = {
      {{"run", "--world", world, "--pilot", pilot, "--max-time", "0.3", "--seed"}, "--seed"},
      {{"run", "--world", world, "--pilot", pilot, "--max-time"}, "--max-time"},
      {{"run", "--world", world, "--pilot", pilot, "--max-time", "0.3", "--set"}, "--set"},
      {{"run", "--world", world, "--pilot", pilot, "--max-time", "0.3", "--fault"}, "--fault"},
      {{"experiment", "--worlds", world, "--trials", "1", "--quiet", "--jobs"}, "--jobs"},
      {{"experiment", "--worlds", world, "--quiet", "--trials"}, "--trials"},
      {{"experiment", "--worlds", world, "--trials", "1", "--quiet", "--shard"}, "--shard"},
      {{"experiment", "--worlds", world, "--trials", "1", "--quiet", "--safety"}, "--safety"},
      {{"experiment", "--worlds", world, "--trials", "1", "--quiet", "--sweep"}, "--sweep"},
      {{"falsify", "--quiet", "--families", "pole", "--trials"}, "--trials"},
      {{"falsify", "--quiet", "--families", "pole", "--trials", "1", "--seed"}, "--seed"},
  };
  for (const auto& [base, flag] : flags)
    for (const std::string& v : values) {
      std::vector<std::string> args = base;
      // --set and --fault take NAME=VALUE: the hostile value goes after a real name.
      args.push_back(flag == "--set" ? "safety.beta=" + v : flag == "--fault" ? "sensor.dropout=" + v : flag == "--sweep" ? "safety.beta=" + v : v);
      const std::string out = Out();
      args.push_back("--out");
      args.push_back(out);
      std::string shown;
      for (const auto& a : args) shown += a + " ";
      Expect(Run(args), shown, {flag}, out);
    }
  EXPECT_GT(refused_, 80);
}

}  // namespace
