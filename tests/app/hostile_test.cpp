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

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <sstream>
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

  // One file of a part replaced by `text`: the command must refuse it naming `names`.
  struct Tampering {
    std::string name, file, text;
    std::vector<std::string> names;
  };
  // Each tampering of a copy of `part`, through `command` PART --out OUT: exit 2 with the
  // names, nothing written; and the untouched copy goes through (exit 0).
  void ExpectEachRefused(const std::string& part, const std::vector<Tampering>& cases,
                         const std::vector<std::string>& command) {
    const std::string copy = scratch_ + "/part";
    auto run = [&](const std::string& out) {
      std::vector<std::string> args = command;
      args.insert(args.end(), {copy, "--out", out});
      return Run(args);
    };
    for (const Tampering& c : cases) {
      fs::remove_all(copy);
      fs::copy(part, copy, fs::copy_options::recursive);
      std::ofstream(copy + "/" + c.file, std::ios::binary) << c.text;
      const std::string out = Out();
      const Outcome o = run(out);
      EXPECT_EQ(o.code, 2) << c.name << ": " << o.err;
      Expect(o, c.name, c.names, out);
    }
    fs::remove_all(copy);
    fs::copy(part, copy, fs::copy_options::recursive);
    const Outcome ok = run(Out());
    EXPECT_EQ(ok.code, 0) << "the untouched part: " << ok.err;
  }

  // A session the game records (offscreen) from the scripted input `script` under
  // dir_/xdg: its directory, or "" with `why` when no GL window can be made.
  std::string RecordSession(const std::string& script, std::string* why) {
    const std::string xdg = dir_.path() + "/xdg";
    const Result rec = RunSkystop({"play", "--script", dir_.Write("s.csv", script), "--size", "96x54", "--operator",
                                   "eve", "--world", "warehouse", "--seed", "2"},
                                  {"XDG_DATA_HOME=" + xdg, "SDL_VIDEODRIVER=offscreen"});
    if (rec.code == 1 && rec.err.find("window") != std::string::npos) {
      *why = "no GL window: " + rec.err;
      return "";
    }
    EXPECT_EQ(rec.code, 0) << rec.err;
    std::string session;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(xdg + "/skystop/sessions/eve", ec)) session = e.path().string();
    if (session.empty()) *why = "the game recorded no session: " + rec.err;
    EXPECT_FALSE(session.empty()) << rec.err;
    return session;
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
  std::string why;
  const std::string session = RecordSession("0.1,confirm\n3.2,forward,0.8\n5.0,cancel\n5.1,quit\n", &why);
  if (session.empty()) GTEST_SKIP() << why;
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


// ---------------------------------------------------------------- issue 27, the input side

// Line-level edits of a table: the cells of line `line` (0: the header), split on commas (the
// tables skystop writes quote no field of these tests' rows).
std::vector<std::string> TableLines(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) v.push_back(l);
  return v;
}
std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
  if (!line.empty() && line.back() == ',') v.push_back("");
  return v;
}
std::string Row(const std::vector<std::string>& cells) {
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  return s;
}
size_t ColumnOf(const std::string& header, const std::string& name) {
  const auto h = Cells(header);
  return static_cast<size_t>(std::find(h.begin(), h.end(), name) - h.begin());
}
// The table with cell (line, column) set to v.
std::string SetCell(const std::string& text, size_t line, const std::string& column, const std::string& v) {
  auto lines = TableLines(text);
  auto cells = Cells(lines.at(line));
  cells.at(ColumnOf(lines.at(0), column)) = v;
  lines[line] = Row(cells);
  return Join(lines);
}
// The table without one column.
std::string DropColumn(const std::string& text, const std::string& column) {
  auto lines = TableLines(text);
  const size_t c = ColumnOf(lines[0], column);
  for (auto& l : lines) {
    auto cells = Cells(l);
    if (c < cells.size()) cells.erase(cells.begin() + static_cast<long>(c));
    l = Row(cells);
  }
  return Join(lines);
}
// A stop row for the trial on line `trial_line` of trials.csv, its kind and seed given.
std::string StopRowFor(const std::string& stops, const std::string& trials, size_t trial_line,
                       const std::string& kind, const std::string& seed) {
  const std::vector<std::string> tl = TableLines(trials);
  const auto th = Cells(tl.at(0)), tr = Cells(tl.at(trial_line));
  std::vector<std::string> row;
  for (const std::string& c : Cells(TableLines(stops)[0])) {
    const auto at = std::find(th.begin(), th.end(), c);
    if (c == "kind") row.push_back(kind);
    else if (c == "seed") row.push_back(seed);
    else if (c == "world" || c == "pilot" || c == "safety") row.push_back(tr.at(static_cast<size_t>(at - th.begin())));
    else if (c == "handed_back" || c == "restop") row.push_back("false");
    else row.push_back("0");
  }
  return Row(row);
}
std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Report on tampered parts (issue 27): every case exits 2 naming the file and its line, column
// or field; never 1 or a signal, and nothing is written.
TEST_F(Hostile, TamperedExperimentPartsAreRefusedNamingFileLineAndColumn) {
  const std::string world = dir_.Write("lane.yaml", kWorld);
  const std::string exp = dir_.path() + "/exp";
  const Result made = RunSkystop({"experiment", "--worlds", world, "--trials", "2", "--safety", "off,on", "--seed",
                                  "5", "--jobs", "2", "--quiet", "--out", exp});
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string trials = Slurp(exp + "/trials.csv"), stops = Slurp(exp + "/stops.csv"),
                    meta = Slurp(exp + "/experiment.json");
  const std::vector<std::string> tl = TableLines(trials);
  const std::string on_line_stop = StopRowFor(stops, trials, 1, "escape", Cells(tl[1])[ColumnOf(tl[0], "seed")]);
  const std::vector<Tampering> cases = {
      {"header-only trials.csv", "trials.csv", tl[0] + "\n", {"trials.csv", "is missing"}},
      {"a row missing", "trials.csv", Join({tl.begin(), tl.end() - 1}), {"trials.csv", "is missing"}},
      {"a row given twice", "trials.csv", trials + tl[1] + "\n", {"trials.csv:", "twice"}},
      {"an extra row (seed not flown)", "trials.csv", trials + Replace(tl[1], ",5,", ",77,") + "\n",
       {"trials.csv:", "column 'seed'"}},
      {"duplicate column names", "trials.csv", Replace(trials, "pilot", "world"), {"trials.csv:1", "twice"}},
      {"a negative time", "trials.csv", SetCell(trials, 1, "time_s", "-1"), {"trials.csv:2", "column 'time_s'"}},
      {"a hex float", "trials.csv", SetCell(trials, 1, "time_s", "0x1p1"), {"trials.csv:2", "column 'time_s'"}},
      {"a number with a space", "trials.csv", SetCell(trials, 2, "mean_speed_mps", " 0.3"),
       {"trials.csv:3", "column 'mean_speed_mps'"}},
      {"a seed of 2^63", "trials.csv", SetCell(trials, 1, "seed", "9223372036854775808"), {"trials.csv:2", "column 'seed'"}},
      {"a world not flown", "trials.csv", SetCell(trials, 1, "world", "elsewhere"), {"trials.csv:2", "column 'world'"}},
      {"a mode not flown", "trials.csv", SetCell(trials, 1, "safety", "brake"), {"trials.csv:2", "column 'safety'"}},
      {"stops_issued against stops.csv", "trials.csv", SetCell(trials, 1, "stops_issued", "7"),
       {"trials.csv:2", "stops_issued"}},
      {"an orphan stop", "stops.csv", stops + StopRowFor(stops, trials, 1, "escape", "99") + "\n", {"stops.csv:"}},
      {"a stop kind teleport", "stops.csv", stops + StopRowFor(stops, trials, 1, "teleport", "5") + "\n",
       {"stops.csv:", "column 'kind'"}},
      {"a stop more than stops_issued", "stops.csv", stops + on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n" +
       on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n" +
       on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n" + on_line_stop + "\n", {"stops.csv:"}},
      {"a fractional seed", "experiment.json", Replace(meta, "\"seed\": 5", "\"seed\": 5.5"), {"experiment.json", "'seed'"}},
      {"a seed of 2^63 in experiment.json", "experiment.json", Replace(meta, "\"seed\": 5", "\"seed\": 9223372036854775808"),
       {"experiment.json", "'seed'"}},
      {"seed + trials past 2^63", "experiment.json", Replace(meta, "\"seed\": 5", "\"seed\": 9223372036854775806"),
       {"experiment.json", "'seed'"}},
      {"trials 1.5", "experiment.json", Replace(meta, "\"trials\": 2", "\"trials\": 1.5"), {"experiment.json", "'trials'"}},
      {"a shard not I/N", "experiment.json", Replace(meta, "\"0/1\"", "\"7/3\""), {"experiment.json", "'shards'"}},
      {"jobs 1.5", "experiment.json", Replace(meta, "\"jobs\": 2", "\"jobs\": 1.5"), {"experiment.json", "'jobs'"}},
  };
  ExpectEachRefused(exp, cases, {"report"});
}

// falsify --merge on tampered cases.csv: it segfaulted on any of 7 columns missing, exited 1
// on bad numbers and took bad modes, families and seeds.
TEST_F(Hostile, TamperedFalsifyPartsAreRefusedNamingFileLineAndColumn) {
  const std::string part = dir_.path() + "/f";
  const Result made = RunSkystop({"falsify", "--quiet", "--families", "pole", "--trials", "2", "--seed", "3",
                                  "--jobs", "2", "--out", part});
  ASSERT_EQ(made.code, 0) << made.err;
  const std::string cases = Slurp(part + "/cases.csv"), meta = Slurp(part + "/falsify.json");
  std::vector<Tampering> all;
  for (const char* c : {"case", "family", "mode", "collided", "observable", "excluded_reason", "round", "stops_issued",
                        "seed", "max_time_s", "min_clearance_m", "score", "params", "failure_mode"})
    all.push_back({std::string("no column ") + c, "cases.csv", DropColumn(cases, c), {"cases.csv:1", std::string("'") + c + "'"}});
  all.push_back({"a bad number", "cases.csv", SetCell(cases, 1, "min_clearance_m", "abc"), {"cases.csv:2", "min_clearance_m"}});
  all.push_back({"a hex number", "cases.csv", SetCell(cases, 1, "score", "0x10"), {"cases.csv:2", "score"}});
  all.push_back({"a bad mode", "cases.csv", SetCell(cases, 1, "mode", "teleport"), {"cases.csv:2", "'mode'"}});
  all.push_back({"a mode not flown", "cases.csv", SetCell(cases, 1, "mode", "limiter"), {"cases.csv:2", "'mode'"}});
  all.push_back({"a bad family", "cases.csv", SetCell(cases, 1, "family", "nosuch"), {"cases.csv:2", "'family'"}});
  all.push_back({"a negative seed", "cases.csv", SetCell(cases, 1, "seed", "-1"), {"cases.csv:2", "'seed'"}});
  all.push_back({"a fractional seed", "cases.csv", SetCell(cases, 1, "seed", "1.5"), {"cases.csv:2", "'seed'"}});
  all.push_back({"a seed of 2^64", "cases.csv", SetCell(cases, 1, "seed", "18446744073709551616"), {"cases.csv:2", "'seed'"}});
  all.push_back({"a max time to inject", "cases.csv", SetCell(cases, 1, "max_time_s", "1;rm"), {"cases.csv:2", "max_time_s"}});
  all.push_back({"an unknown family in falsify.json", "falsify.json", Replace(meta, "\"pole\"", "\"nosuch\""),
                 {"falsify.json", "'families'"}});
  all.push_back({"a fractional seed in falsify.json", "falsify.json", Replace(meta, "\"seed\": 3", "\"seed\": 3.5"),
                 {"falsify.json", "'seed'"}});
  all.push_back({"jobs 2.5 in falsify.json", "falsify.json", Replace(meta, "\"jobs\": 2", "\"jobs\": 2.5"),
                 {"falsify.json", "'jobs'"}});
  all.push_back({"a negative hull radius", "falsify.json", Replace(meta, "\"hull_radius_m\": ", "\"hull_radius_m\": -"),
                 {"falsify.json", "'hull_radius_m'"}});
  ExpectEachRefused(part, all, {"falsify", "--merge"});
}

// Caps while parsing, one number grammar, names, generator arithmetic and work bounds: each
// refused (exit 2) naming the file and line or field, within the 10 s and 3 GB Run allows.
TEST_F(Hostile, InputsBeyondTheirBoundsAreRefusedWhileRead) {
  const std::string pilot = dir_.Write("pilot.yaml", kPilot);
  const std::string world = dir_.Write("world.yaml", kWorld);
  auto with = [&](const std::string& from, const std::string& to) { return Replace(kWorld, from, to); };
  struct Case {
    std::string name, world_text, pilot_text;
    std::vector<std::string> extra, names;
  };
  // 60 MB of YAML (under the 256 MiB file cap): refused after a million libyaml events.
  std::string big = "name: big\nbounds: {min: [-10, -10, 0], max: [10, 10, 5]}\nextra: [";
  big.reserve(60u << 20);
  while (big.size() < (60u << 20)) big += "1,2,3,4,5,6,7,8,9,0,";
  big += "1]\n";
  std::string long_timeline = "type: timeline\ncommands:\n";
  for (int i = 0; i < 160000; ++i) long_timeline += "- {t: " + std::to_string(i) + "}\n";
  const std::vector<Case> cases = {
      {"60 MB of YAML", big, "", {}, {"mutant_world.yaml:", "YAML nodes"}},
      {"a timeline over the cap", "", long_timeline, {}, {"mutant_pilot.yaml:", "commands"}},
      {"a hex float", with("height: 4", "height: 0x1p1"), "", {}, {"mutant_world.yaml:", "height"}},
      {"a hex integer", with("height: 4", "height: 0x10"), "", {}, {"mutant_world.yaml:", "height"}},
      {"a quoted number with a space", with("height: 4", "height: ' 4'"), "", {}, {"mutant_world.yaml:", "height"}},
      {"inf where a finite number is expected", with("height: 4", "height: .inf"), "", {}, {"mutant_world.yaml:", "height"}},
      {"a name with a C1 control", with("name: hall", "name: \"hall\\u0085\""), "", {}, {"mutant_world.yaml:", "name"}},
      {"a name of a zero-width space", with("name: hall", "name: \"\\u200B\""), "", {}, {"mutant_world.yaml:", "name"}},
      {"a name with a bidi override", with("name: hall", "name: \"ha\\u202Ell\""), "", {}, {"mutant_world.yaml:", "name"}},
      {"a name with a BOM", with("name: hall", "name: \"\\uFEFFhall\""), "", {}, {"mutant_world.yaml:", "name"}},
      {"a name of no-break spaces", with("name: hall", "name: \"\\u00A0\\u3000\""), "", {}, {"mutant_world.yaml:", "name"}},
      {"forest density 1e300", with("count: 6", "density: 1e300"), "", {}, {"mutant_world.yaml:", "density"}},
      {"a region of +-1.7e308", with("region: {min: [-4, -8], max: [6, 8]}", "region: {min: [-1.7e308, -1.7e308], max: [1.7e308, 1.7e308]}"),
       "", {}, {"mutant_world.yaml:", "region"}},
      {"rays x rate_hz", "", "", {"--set", "sensor.rays=200000", "--set", "sensor.rate_hz=250"},
       {"rays x rate_hz", "200000 x 250", "2000000"}},
      {"--set with a space", "", "", {"--set", "safety.beta= 0.3"}, {"--set"}},
      {"--set with a hex float", "", "", {"--set", "safety.beta=0x1p-2"}, {"--set"}},
      {"--max-time 0x10", "", "", {"--max-time", "0x10"}, {"--max-time"}},
  };
  for (const Case& c : cases) {
    const std::string w = c.world_text.empty() ? world : dir_.Write("mutant_world.yaml", c.world_text);
    const std::string p = c.pilot_text.empty() ? pilot : dir_.Write("mutant_pilot.yaml", c.pilot_text);
    std::vector<std::string> args = {"run", "--world", w, "--pilot", p, "--max-time", "0.3"};
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const std::string out = Out();
    args.push_back("--out");
    args.push_back(out);
    const Outcome o = Run(args);
    EXPECT_EQ(o.code, 2) << c.name << ": " << o.err;
    Expect(o, c.name, c.names, out);
  }
  // Within the bounds, the same keys fly: 200000 rays at 10 Hz, a forest of 0.05 per m^2.
  const Outcome ok = Run({"run", "--world", dir_.Write("ok.yaml", with("count: 6", "density: 0.05")), "--pilot", pilot,
                          "--max-time", "0.1", "--set", "sensor.rays=200000", "--set", "sensor.rate_hz=10"});
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// An error message quoting a file's text carries no terminal escape (ESC, OSC, bidi).
TEST_F(Hostile, MessagesQuotingFilesCarryNoTerminalEscapes) {
  const std::string pilot = dir_.Write("pilot.yaml", kPilot);
  const std::string w = dir_.Write("esc.yaml", Replace(kWorld, "height: 4", "height: \"4\\e]0;pwned\\a\\u202E\""));
  const Outcome o = Run({"run", "--world", w, "--pilot", pilot, "--max-time", "0.1"});
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(o.err.find('\x1b'), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find('\a'), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("\xE2\x80\xAE"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("\\x1B"), std::string::npos) << o.err;
}


// A session's stored values are read back as strictly as the flags they came from (seed -1,
// 1.5 or 1e30, dt <= 0, max_speed <= 0, max_time < 0 replayed with exit 0), and `sessions`
// prints no escape sequence a session file holds.
TEST_F(Hostile, StoredSessionValuesAreCheckedAndPrintedEscaped) {
  std::string why;
  const std::string session = RecordSession("0.1,confirm\n3.2,forward,0.8\n5.0,cancel\n5.1,quit\n", &why);
  if (session.empty()) GTEST_SKIP() << why;
  const std::string xdg = dir_.path() + "/xdg";
  const std::string json = Slurp(session + "/session.json");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"seed", "-1"}, {"seed", "1.5"}, {"seed", "1e30"}, {"seed", "9223372036854775808"}, {"dt", "0"}, {"dt", "-0.004"},
      {"max_speed", "-5"}, {"max_speed", "0"}, {"max_time", "-1"}};
  const std::string copy = scratch_ + "/session";
  for (const auto& [key, value] : bad) {
    fs::remove_all(copy);
    fs::copy(session, copy, fs::copy_options::recursive);
    const std::regex one("\"" + key + "\": [^,\\n}]+");
    const std::string m = std::regex_replace(json, one, "\"" + key + "\": " + value, std::regex_constants::format_first_only);
    ASSERT_NE(m, json) << key;
    std::ofstream(copy + "/session.json", std::ios::binary) << m;
    const Outcome o = Run({"replay", copy, "--quiet"});
    EXPECT_EQ(o.code, 2) << key << " = " << value << ": " << o.err;
    Expect(o, key + " = " + value, {"session.json:", "'" + key + "'"});
  }
  // ESC, OSC and a bidi override in the file reach the terminal as visible escapes.
  const std::string tampered = std::regex_replace(json, std::regex("\"started\": \"[^\"]*\""),
                                                  "\"started\": \"\\u001b]0;pwned\\u0007\\u202e\"");
  std::ofstream(session + "/session.json", std::ios::binary) << tampered;
  const Result list = RunSkystop({"sessions"}, {"XDG_DATA_HOME=" + xdg});
  EXPECT_EQ(list.code, 0) << list.err;
  EXPECT_EQ(list.out.find('\x1b'), std::string::npos) << list.out;
  EXPECT_EQ(list.out.find("\xE2\x80\xAE"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("\\x1B]0;pwned"), std::string::npos) << list.out;
}


// A missing shader is bad input naming it (it exited 1), and nothing is written.
TEST_F(Hostile, AMissingShaderIsRefusedNamingIt) {
  const std::string assets = dir_.path() + "/assets";
  fs::copy(SKYSTOP_ASSETS_DIR, assets, fs::copy_options::recursive);
  fs::remove(assets + "/shaders/mesh.frag");
  const std::string png = scratch_ + "/shot.png";
  const Outcome o = Run({"shot", "--world", dir_.Write("world.yaml", kWorld), "--size", "64x36", "--out", png},
                        {"SKYSTOP_ASSETS=" + Quote(assets)});
  if (o.code == 1 && o.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL context: " << o.err;
  EXPECT_EQ(o.code, 2) << o.err;
  Expect(o, "a missing shader", {"mesh.frag"}, png);
}


// The numeric flags of play and gamepad take the one number grammar too (CLI11 read hex,
// leading spaces and inf): refused before any window or pad is opened.
TEST_F(Hostile, PlayAndGamepadNumbersTakeTheOneGrammar) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> flags = {
      {{"play", "--max-frames", "1", "--max-speed"}, "--max-speed"},
      {{"play", "--max-frames", "1", "--forest-density"}, "--forest-density"},
      {{"play", "--max-frames", "1", "--render-scale"}, "--render-scale"},
      {{"gamepad", "--wait"}, "--wait"},
      {{"gamepad", "--seconds"}, "--seconds"},
      {{"gamepad", "--calibrate", "--rest"}, "--rest"},
      {{"gamepad", "--calibrate", "--move"}, "--move"}};
  for (const auto& [base, flag] : flags)
    for (const std::string v : {"0x10", "0x1p1", " 1", "1 ", "inf", "nan", "1e999"}) {
      std::vector<std::string> args = base;
      args.push_back(v);
      const Outcome o = Run(args, {"SDL_VIDEODRIVER=offscreen"});
      EXPECT_EQ(o.code, 2) << flag << " '" << v << "': " << o.err;
      Expect(o, flag + " '" + v + "'", {flag, "expected a finite decimal number"});
    }
}

}  // namespace
