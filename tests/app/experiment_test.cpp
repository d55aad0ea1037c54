// `skystop experiment` and `skystop report` end to end with the real binary (interfaces.md
// section 5): the files are there and add up, a sharded run merged by `report` equals the
// unsharded run, and bad arguments exit 2 leaving nothing behind.
#include "cli_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <set>

namespace {

using namespace skystop_test;

const char* const kWorld = kLaneWorld;


/// stops.csv without the one wall-clock column.
std::string StopsWithoutClock(const std::string& path) {
  const Csv c = ReadCsv(path);
  const int p = c.Col("plan_time_us");
  std::string out;
  for (auto r : c.rows) {
    if (p >= 0) r.erase(r.begin() + p);
    for (const auto& f : r) out += f + ",";
    out += "\n";
  }
  return out;
}

TEST(Experiment, TwoTrialsEndToEndFilesPresentTablesParseCountsAddUp) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string pilot = d.Write("push.yaml", "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n");
  const std::string out = d.path() + "/exp";
  const Result r = RunSkystop({"experiment", "--worlds", world, "--trials", "2", "--safety", "off,on",
                               "--pilot", pilot, "--seed", "5", "--jobs", "2", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"trials.csv", "stops.csv", "report.md", "experiment.json",
                        "plots/success_speed.png", "plots/stop_scatter_lane.png", "plots/track_lane_trial1.png",
                        "plots/cstop_lane_trial1.png", "plots/stop_cost.png"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;

  const Csv trials = ReadCsv(out + "/trials.csv");
  for (const char* col : {"world", "pilot", "safety", "seed", "outcome", "collided", "time_s",
                          "mean_speed_mps", "mean_obstacle_distance_m", "min_obstacle_distance_m",
                          "stops_issued"})
    EXPECT_GE(trials.Col(col), 0) << "trials.csv lacks " << col;
  ASSERT_EQ(trials.rows.size(), 4u);  // 1 world x 2 trials x 2 modes
  // Paired: both modes fly seeds 5 and 6.
  std::map<std::string, std::set<std::string>> seeds;
  for (const auto& row : trials.rows) seeds[row[trials.Col("safety")]].insert(row[trials.Col("seed")]);
  EXPECT_EQ(seeds["off"], (std::set<std::string>{"5", "6"}));
  EXPECT_EQ(seeds["on"], (std::set<std::string>{"5", "6"}));
  // The pushing timeline hits the pillar without safety and is stopped with it.
  int stops_in_trials = 0;
  for (const auto& row : trials.rows) {
    const std::string mode = row[trials.Col("safety")];
    if (mode == "off") {
      EXPECT_EQ(row[trials.Col("outcome")], "collision");
    } else {
      EXPECT_EQ(row[trials.Col("collided")], "false");
    }
    stops_in_trials += std::stoi(row[trials.Col("stops_issued")]);
  }
  const Csv stops = ReadCsv(out + "/stops.csv");
  for (const char* col : {"world", "pilot", "safety", "seed", "t", "speed_mps", "obstacle_distance_m",
                          "angle_deg", "c_stop", "kind", "plan_time_us"})
    EXPECT_GE(stops.Col(col), 0) << "stops.csv lacks " << col;
  EXPECT_EQ(static_cast<int>(stops.rows.size()), stops_in_trials);
  EXPECT_GE(stops_in_trials, 2);

  // The report's tables are there, with the paper's rows and our counts.
  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("## Table I"), std::string::npos);
  EXPECT_NE(md.find("## Table II"), std::string::npos);
  EXPECT_NE(md.find("| off (no safety) | 0 % |"), std::string::npos) << md;
  EXPECT_NE(md.find("on (the paper's method)"), std::string::npos);

  // Where each stop's time went: the phases add up to the trial's intervention time, and a
  // pilot that never lets go of the stick is held the whole time "before sticks centred".
  for (const char* col : {"stop_s", "await_neutral_s", "recovery_s", "refused_s", "refusals",
                          "held_s", "handed_back", "restop", "trigger", "since_handback_s"})
    EXPECT_GE(stops.Col(col), 0) << "stops.csv lacks " << col;
  std::map<std::string, double> booked;
  for (const auto& row : stops.rows) {
    EXPECT_EQ(row[stops.Col("recovery_s")], "0.000");
    EXPECT_EQ(row[stops.Col("held_s")], row[stops.Col("await_neutral_s")]);
    EXPECT_EQ(row[stops.Col("trigger")], "c_stop");
    booked[row[stops.Col("seed")]] +=
        std::stod(row[stops.Col("stop_s")]) + std::stod(row[stops.Col("held_s")]);
  }
  for (const auto& row : trials.rows) {
    if (row[trials.Col("safety")] != "on") continue;
    EXPECT_NEAR(booked[row[trials.Col("seed")]], std::stod(row[trials.Col("intervention_time_s")]),
                0.01);
  }
  EXPECT_NE(md.find("## Where a stop's time goes"), std::string::npos);
  EXPECT_NE(md.find("| lane | on | " + std::to_string(stops_in_trials) + " |"), std::string::npos) << md;
}

TEST(Experiment, ShardedRunMergedByReportEqualsTheUnshardedRun) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::vector<std::string> common = {"--worlds", world, "--trials", "3", "--safety", "all",
                                           "--pilot", "operator", "--seed", "11", "--jobs", "2", "--quiet"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"experiment"};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_EQ(RunSkystop(with({"--out", d.path() + "/whole"})).code, 0);
  ASSERT_EQ(RunSkystop(with({"--shard", "0/2", "--out", d.path() + "/s0"})).code, 0);
  ASSERT_EQ(RunSkystop(with({"--shard", "1/2", "--out", d.path() + "/s1"})).code, 0);
  const Result m = RunSkystop({"report", d.path() + "/s1", d.path() + "/s0", "--out", d.path() + "/merged"});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Slurp(d.path() + "/merged/trials.csv"), Slurp(d.path() + "/whole/trials.csv"));
  EXPECT_EQ(StopsWithoutClock(d.path() + "/merged/stops.csv"), StopsWithoutClock(d.path() + "/whole/stops.csv"));
  EXPECT_EQ(ReadCsv(d.path() + "/s0/trials.csv").rows.size() + ReadCsv(d.path() + "/s1/trials.csv").rows.size(),
            ReadCsv(d.path() + "/whole/trials.csv").rows.size());
  // Merging the same shard twice is refused.
  const Result dup = RunSkystop({"report", d.path() + "/s0", d.path() + "/s0", "--out", d.path() + "/dup"});
  EXPECT_EQ(dup.code, 2);
  EXPECT_FALSE(fs::exists(d.path() + "/dup"));
}

TEST(Experiment, BadArgumentsExitTwoAndLeaveNothingBehind) {
  TempDir d;
  const std::string out = d.path() + "/never";
  const std::vector<std::vector<std::string>> cases = {
      {"--trials", "0"},
      {"--shard", "3/2"},
      {"--shard", "x"},
      {"--safety", "off,sometimes"},
      {"--worlds", d.path() + "/missing.yaml"},
      {"--pilot", d.path() + "/missing.yaml"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> a = {"experiment", "--trials", "1", "--out", out};
    a.insert(a.end(), c.begin(), c.end());
    const Result r = RunSkystop(a);
    EXPECT_EQ(r.code, 2) << c[0] << " " << c[1] << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(c[0] == "--worlds" || c[0] == "--pilot" ? "missing.yaml" : c[0]), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out)) << "left " << out << " behind for " << c[0];
  }
  // An unwritable --out.
  const Result r = RunSkystop({"experiment", "--trials", "1", "--out", "/proc/skystop-no/such"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  // report of a directory that is no experiment.
  const Result rep = RunSkystop({"report", d.path(), "--out", d.path() + "/m"});
  EXPECT_EQ(rep.code, 2);
  EXPECT_NE(rep.err.find("experiment.json"), std::string::npos) << rep.err;
  EXPECT_FALSE(fs::exists(d.path() + "/m"));
}


// report validates every column and value it reads before writing anything: a trials.csv
// or stops.csv with a column missing used to segfault (its index -1 was used), a
// non-numeric cell exited 1 ("stod") with --out half-filled, and "exploded" or "maybe"
// passed as an outcome or a safety mode.
TEST(Report, CorruptPartsExitTwoNamingFileLineAndColumnAndWriteNothing) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string pilot = d.Write("push.yaml", "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n");
  const std::string good = d.path() + "/good";
  ASSERT_EQ(RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "off,on", "--pilot",
                        pilot, "--quiet", "--jobs", "1", "--out", good})
                .code,
            0);
  const std::string trials = Slurp(good + "/trials.csv"), stops = Slurp(good + "/stops.csv");
  ASSERT_NE(stops.find('\n'), stops.size() - 1) << "the case must issue a stop";
  // Edits of the first data row (line 2) of a file.
  auto edit = [](std::string csv, const std::string& column, const std::string& value, bool drop) {
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
      rows.push_back(f);
    }
    const size_t c = std::find(rows[0].begin(), rows[0].end(), column) - rows[0].begin();
    if (drop) {
      for (auto& r : rows) r.erase(r.begin() + c);
    } else {
      rows[1][c] = value;
    }
    std::string out;
    for (const auto& r : rows) {
      for (size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + r[i];
      out += "\n";
    }
    return out;
  };
  struct Bad {
    std::string file, column, value;
    bool drop;
    std::string needle;
  };
  // experiment.json values as experiment writes them.
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"\"trials\": 1", "\"trials\": -1"}, {"\"off\"", "\"maybe\""}}) {
    SCOPED_TRACE(to);
    const std::string part = d.path() + "/meta";
    fs::remove_all(part);
    fs::copy(good, part, fs::copy_options::recursive);
    std::string meta = Slurp(part + "/experiment.json");
    ASSERT_NE(meta.find(from), std::string::npos) << meta;
    meta.replace(meta.find(from), from.size(), to);
    std::ofstream(part + "/experiment.json") << meta;
    ExpectBadInput(RunSkystop({"report", part, "--out", d.path() + "/out"}), {"experiment.json"});
    EXPECT_FALSE(fs::exists(d.path() + "/out"));
  }
  const std::vector<Bad> bad = {
      {"trials.csv", "mean_speed_mps", "", true, "missing"},
      {"trials.csv", "outcome", "", true, "missing"},
      {"stops.csv", "speed_mps", "", true, "missing"},
      {"stops.csv", "angle_deg", "", true, "missing"},
      {"trials.csv", "time_s", "fast", false, ":2: column 'time_s'"},
      {"trials.csv", "outcome", "exploded", false, ":2: column 'outcome'"},
      {"trials.csv", "safety", "maybe", false, ":2: column 'safety'"},
      {"trials.csv", "seed", "-1", false, ":2: column 'seed'"},
      {"stops.csv", "c_stop", "inf", false, ":2: column 'c_stop'"},
      {"stops.csv", "held_s", "long", false, ":2: column 'held_s'"},
      {"stops.csv", "restop", "maybe", false, ":2: column 'restop'"},
      {"stops.csv", "refusals", "-2", false, ":2: column 'refusals'"},
      // Columns the figures read: a stop's position and the point it stopped for.
      {"stops.csv", "x", ".inf", false, ":2: column 'x'"},
      {"stops.csv", "trigger_z", "high", false, ":2: column 'trigger_z'"},
      // Not UTF-8: a column name reaches manifest.json (it threw there: exit 1).
      {"stops.csv", "kind", "esc\xff" "ape", false, ":2: column 'kind': expected UTF-8 text"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.file + " " + b.column + " " + b.value);
    const std::string part = d.path() + "/part";
    fs::remove_all(part);
    fs::copy(good, part, fs::copy_options::recursive);
    const std::string original = b.file == "trials.csv" ? trials : stops;
    std::ofstream(part + "/" + b.file) << edit(original, b.column, b.value, b.drop);
    const std::string out = d.path() + "/out";
    const Result r = RunSkystop({"report", part, "--out", out});
    ExpectBadInput(r, {b.file, b.column, b.needle});
    EXPECT_FALSE(fs::exists(out)) << "report left " << out << " behind";
  }
}

TEST(Report, NamesWithCommasAndQuotesRoundTripThroughQuotedCsv) {
  // A world named with a comma and a quote: trials.csv quotes the field (RFC 4180) and
  // report reads it back as one field.
  TempDir d;
  std::string w = kWorld;
  w.replace(w.find("name: "), w.find('\n', w.find("name: ")) - w.find("name: "),
            "name: \"lane, \\\"wide\\\"\"");
  const std::string world = d.Write("lane.yaml", w);
  const std::string pilot = d.Write("push.yaml", "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n");
  const std::string out = d.path() + "/exp";
  const Result r = RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "on", "--pilot",
                               pilot, "--quiet", "--jobs", "1", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(Slurp(out + "/trials.csv").find("\"lane, \"\"wide\"\"\""), std::string::npos)
      << Slurp(out + "/trials.csv");
  const Result rep = RunSkystop({"report", out, "--out", d.path() + "/again"});
  EXPECT_EQ(rep.code, 0) << rep.err;
  EXPECT_EQ(Slurp(out + "/trials.csv"), Slurp(d.path() + "/again/trials.csv"));
}

}  // namespace

namespace {

// interfaces.md section 6: a sweep of two values flies the same seeds at both, one column
// per swept key, two rows per cell; the report has the sweep's table and plot.
TEST(Experiment, SweepOfTwoValuesGivesARowPerValueWhereTheModeReadsTheKey) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string pilot = d.Write("push.yaml", "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n");
  const std::string out = d.path() + "/sweep";
  const Result r = RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "off,on", "--pilot",
                               pilot, "--quiet", "--jobs", "2", "--sweep", "safety.beta=0.2,0.5",
                               "--set", "safety.always_stop_distance=0.4", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv t = ReadCsv(out + "/trials.csv");
  const int cb = t.Col("safety.beta"), cs = t.Col("safety");
  ASSERT_GE(cb, 0) << "no column for the swept key";
  std::map<std::string, std::multiset<std::string>> values;  // mode -> beta values
  for (const auto& row : t.rows) values[row[cs]].insert(row[cb]);
  EXPECT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(values["on"], (std::multiset<std::string>{"0.2", "0.5"}));
  // `off` reads no safety.* key: flown once, its beta cell empty (it stands for both).
  EXPECT_EQ(values["off"], (std::multiset<std::string>{""}));
  const std::string report = Slurp(out + "/report.md");
  EXPECT_NE(report.find("## Parameter sweep"), std::string::npos);
  EXPECT_NE(report.find("`safety.always_stop_distance=0.4`"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/plots/sweep_safety_beta.png"));
  // report re-makes the same from the files (the grid point tells the trials apart).
  const std::string again = d.path() + "/again";
  const Result rep = RunSkystop({"report", out, "--out", again});
  ASSERT_EQ(rep.code, 0) << rep.err;
  EXPECT_EQ(Slurp(again + "/trials.csv"), Slurp(out + "/trials.csv"));
  auto sweep_table = [](const std::string& md) { return md.substr(md.find("## Parameter sweep"), md.find("## Table I") - md.find("## Parameter sweep")); };
  EXPECT_EQ(sweep_table(Slurp(again + "/report.md")), sweep_table(report));
  const std::string meta = Slurp(out + "/experiment.json");
  EXPECT_NE(meta.find("\"safety.always_stop_distance=0.4\""), std::string::npos) << meta;
  // A bad sweep is refused before anything is written.
  const std::string bad = d.path() + "/bad";
  ExpectBadInput(RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--sweep", "safety.beta=0.2,abc",
                             "--out", bad}),
                 {"--sweep", "safety.beta"});
  ExpectBadInput(RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--sweep", "safety.beta=0.2",
                             "--set", "safety.beta=0.3", "--out", bad}),
                 {"also given with --set"});
  EXPECT_FALSE(fs::exists(bad));
  // A fault sweep: the same, with the fault's column, and the fault recorded in the summary's terms.
  const std::string fo = d.path() + "/faults";
  const Result f = RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "on", "--pilot", pilot,
                               "--quiet", "--fault-sweep", "sensor.dropout=0,0.5", "--fault", "wind.speed=1",
                               "--out", fo});
  ASSERT_EQ(f.code, 0) << f.err;
  const Csv ft = ReadCsv(fo + "/trials.csv");
  const int cf = ft.Col("fault.sensor.dropout");
  ASSERT_GE(cf, 0);
  ASSERT_EQ(ft.rows.size(), 2u);
  EXPECT_EQ(ft.rows[0][cf], "0");
  EXPECT_EQ(ft.rows[1][cf], "0.5");
  EXPECT_NE(Slurp(fo + "/report.md").find("`fault.sensor.dropout`"), std::string::npos);
  EXPECT_NE(Slurp(fo + "/experiment.json").find("fault.wind.speed=1"), std::string::npos);
  ExpectBadInput(RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--fault-sweep", "sensor.dropout=2",
                             "--out", bad}),
                 {"--fault-sweep", "sensor.dropout"});
}

// An --out that holds a run is refused unless --force; --force removes only what skystop
// wrote (the files its manifest lists); an interrupted run (manifest not complete) is not accepted by report.
TEST(Experiment, OutOverARunRefusesUnlessForceAndReportRefusesAnUnfinishedRun) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string pilot = d.Write("push.yaml", "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n");
  const std::string out = d.path() + "/exp";
  const std::vector<std::string> args = {"experiment", "--worlds", world, "--trials", "1", "--safety", "off",
                                         "--pilot", pilot, "--quiet", "--out", out};
  ASSERT_EQ(RunSkystop(args).code, 0);
  EXPECT_NE(Slurp(out + "/manifest.json").find("\"complete\": true"), std::string::npos);
  ExpectBadInput(RunSkystop(args), {"--out", "already holds a run", "--force"});
  std::vector<std::string> forced = args;
  forced.push_back("--force");
  std::ofstream(out + "/stale.txt") << "from before";  // not the run's: --force leaves it, and refuses
  ExpectBadInput(RunSkystop(forced), {"--out", "stale.txt", "not one of them"});
  EXPECT_TRUE(fs::exists(out + "/stale.txt"));
  fs::remove(out + "/stale.txt");
  ASSERT_EQ(RunSkystop(forced).code, 0);
  // A directory skystop did not write is never emptied.
  const std::string mine = d.path() + "/mine";
  fs::create_directories(mine);
  std::ofstream(mine + "/thesis.tex") << "precious";
  std::vector<std::string> into_mine = forced;
  into_mine[into_mine.size() - 2] = mine;
  ExpectBadInput(RunSkystop(into_mine), {"--out", "left alone"});
  EXPECT_TRUE(fs::exists(mine + "/thesis.tex"));
  // A run that did not finish: report refuses its files.
  std::string manifest = Slurp(out + "/manifest.json");
  manifest.replace(manifest.find("\"complete\": true"), 16, "\"complete\": false");
  std::ofstream(out + "/manifest.json") << manifest;
  ExpectBadInput(RunSkystop({"report", out, "--out", d.path() + "/merged"}), {"manifest.json", "did not finish"});
  EXPECT_FALSE(fs::exists(d.path() + "/merged/report.md"));
}

}  // namespace

namespace {

// interfaces.md section 6: an experiment interrupted (SIGINT) keeps the trials it finished;
// --resume with the same command flies only the rest, and the result is the uninterrupted
// run's, byte for byte; another command cannot resume it, and report refuses it meanwhile.
TEST(Experiment, InterruptedRunResumesToTheUninterruptedResult) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string a = d.path() + "/a", b = d.path() + "/b";
  const std::vector<std::string> args = {"experiment", "--worlds", world, "--trials", "5", "--safety", "off,on",
                                         "--seed", "7", "--quiet"};
  // A real SIGINT, raised by the run on itself after 4 of its 10 trials (a timer would race
  // the machine: a sanitizer build is ten times slower).
  std::vector<std::string> first = args;
  first.insert(first.end(), {"--jobs", "1", "--out", a});
  const Result interrupted = RunSkystop(first, {"SKYSTOP_TEST_SIGINT_AFTER_TRIALS=4"});
  ASSERT_EQ(interrupted.code, 130) << "the run must be interrupted mid-way: " << interrupted.err;
  EXPECT_NE(interrupted.err.find("4 of 10 trials are kept"), std::string::npos) << interrupted.err;
  EXPECT_NE(interrupted.err.find("--resume"), std::string::npos) << interrupted.err;
  size_t kept = 0;
  for (const auto& e : fs::directory_iterator(a + "/.skystop-work/.progress"))
    kept += e.path().string().find(".trial.csv") != std::string::npos;
  EXPECT_EQ(kept, 4u);
  EXPECT_FALSE(fs::exists(a + "/trials.csv")) << "nothing unfinished is in view";
  ExpectBadInput(RunSkystop({"report", a, "--out", d.path() + "/rep"}), {"did not finish"});
  std::vector<std::string> again = args;
  again.insert(again.end(), {"--out", a});
  ExpectBadInput(RunSkystop(again), {"--resume"});  // refused without it
  std::vector<std::string> other = again;
  other[4] = "4";
  other.push_back("--resume");
  ExpectBadInput(RunSkystop(other), {"the same command"});
  again.push_back("--resume");
  const Result r = RunSkystop(again);
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> fresh = args;
  fresh.insert(fresh.end(), {"--out", b});
  const Result uninterrupted = RunSkystop(fresh);
  ASSERT_EQ(uninterrupted.code, 0) << uninterrupted.err;
  EXPECT_EQ(Slurp(a + "/trials.csv"), Slurp(b + "/trials.csv"));
  EXPECT_EQ(StopsWithoutClock(a + "/stops.csv"), StopsWithoutClock(b + "/stops.csv"));
  EXPECT_FALSE(fs::exists(a + "/.progress"));
  EXPECT_FALSE(fs::exists(a + "/.skystop-work"));
  // Resuming a complete run does nothing and says so.
  const Result again_done = RunSkystop(again);
  EXPECT_EQ(again_done.code, 0);
  EXPECT_NE(again_done.err.find("nothing to resume"), std::string::npos) << again_done.err;
}

}  // namespace

namespace {

// Issue 14 item 5: units for every CSV. Each output directory's manifest.json describes
// every CSV in it, column by column in the header's order, each with a unit (a swept
// parameter's column takes its parameter's) and a meaning; none is left undeclared.
void ExpectEveryCsvDescribed(const std::string& dir, size_t at_least) {
  const nlohmann::json m = nlohmann::json::parse(Slurp(dir + "/manifest.json"));
  ASSERT_TRUE(m.contains("columns")) << dir;
  size_t csvs = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".csv") continue;
    ++csvs;
    const std::string rel = fs::relative(e.path(), dir).string();
    ASSERT_TRUE(m["columns"].contains(rel)) << dir << ": " << rel << " has no columns in the manifest";
    std::ifstream in(e.path());
    std::string header;
    std::getline(in, header);
    std::string names;
    for (const auto& c : m["columns"][rel]) {
      names += (names.empty() ? "" : ",") + c["name"].get<std::string>();
      EXPECT_TRUE(c["unit"].is_string()) << rel << ": column " << c["name"] << " has no unit";
      EXPECT_FALSE(c.value("meaning", std::string()).empty()) << rel << ": column " << c["name"];
    }
    EXPECT_EQ(names, header) << rel;
  }
  EXPECT_GE(csvs, at_least) << dir;
}

TEST(Columns, EveryCsvOfEveryOutputDirectoryHasItsUnitsInTheManifest) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  const std::string run = d.path() + "/run", exp = d.path() + "/exp", rep = d.path() + "/rep",
                    fal = d.path() + "/fal";
  ASSERT_EQ(RunSkystop({"run", "--world", world, "--max-time", "2", "--out", run}).code, 0);
  ExpectEveryCsvDescribed(run, 1);
  const Result e = RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "off,on", "--quiet",
                               "--sweep", "safety.beta=0.3,0.4", "--fault-sweep", "wind.speed=0,1", "--out", exp});
  ASSERT_EQ(e.code, 0) << e.err;
  ExpectEveryCsvDescribed(exp, 4);
  const nlohmann::json m = nlohmann::json::parse(Slurp(exp + "/manifest.json"));
  bool beta = false;
  for (const auto& c : m["columns"]["trials.csv"])
    if (c["name"] == "safety.beta") beta = c["meaning"].get<std::string>().find("swept") != std::string::npos;
  EXPECT_TRUE(beta) << "the swept parameter's column is described as one";
  ASSERT_EQ(RunSkystop({"report", exp, "--out", rep}).code, 0);
  ExpectEveryCsvDescribed(rep, 2);
  const Result f = RunSkystop({"falsify", "--trials", "4", "--families", "pole", "--quiet", "--out", fal});
  ASSERT_EQ(f.code, 0) << f.err;
  ExpectEveryCsvDescribed(fal, 1);
  const Result table = RunSkystop({"params", "--columns"});
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("plan_time_us"), std::string::npos) << table.out;
  EXPECT_TRUE(std::regex_search(table.out, std::regex("\nc_stop_point_angle_deg +deg +its angle"))) << table.out;
}

}  // namespace

namespace {

// Issue 26: a mode the swept keys cannot change is flown once per seed and counted once.

/// The 95 % Wilson interval of k in n, in whole percent as the report prints it ("21–94 %").
std::string WilsonText(int k, int n) {
  const double z = 1.959964, p = double(k) / n, z2 = z * z;
  const double c = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double h = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1 + z2 / n);
  char b[64];
  std::snprintf(b, sizeof b, "%.0f–%.0f %%", 100 * std::max(0.0, c - h), 100 * std::min(1.0, c + h));
  return b;
}

/// The report.md line that starts with `prefix` ("" when none).
std::string LineOf(const std::string& md, const std::string& prefix) {
  const size_t at = md.find("\n" + prefix);
  return at == std::string::npos ? "" : md.substr(at + 1, md.find('\n', at + 1) - at - 1);
}

/// The rows of trials.csv under `mode`.
std::vector<std::vector<std::string>> RowsOf(const Csv& t, const std::string& mode) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& r : t.rows)
    if (r[t.Col("safety")] == mode) rows.push_back(r);
  return rows;
}

class SweepOnce : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    world_ = dir_->Write("lane.yaml", kWorld);
    out_ = dir_->path() + "/whole";
    const Result r = RunSkystop(Args({"--jobs", "2", "--out", out_}));
    ASSERT_EQ(r.code, 0) << r.err;
    err_ = r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  /// The experiment: 3 trials, off and on, beta at two values; `extra` appended (--jobs, --out).
  static std::vector<std::string> Args(const std::vector<std::string>& extra) {
    std::vector<std::string> a = {"experiment", "--worlds", world_, "--trials", "3", "--safety", "off,on",
                                  "--seed", "1", "--sweep", "safety.beta=0.2,0.4"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  static TempDir* dir_;
  static std::string world_, out_, err_;
};
TempDir* SweepOnce::dir_ = nullptr;
std::string SweepOnce::world_, SweepOnce::out_, SweepOnce::err_;

TEST_F(SweepOnce, OffIsFlownOncePerSeedAndEveryTableCountsEachTrialOnce) {
  const Csv t = ReadCsv(out_ + "/trials.csv");
  const auto off = RowsOf(t, "off"), on = RowsOf(t, "on");
  ASSERT_EQ(off.size(), 3u) << "exactly 3 off trials for 3 seeds";
  ASSERT_EQ(on.size(), 6u) << "on at both values of beta";
  std::multiset<std::string> off_seeds;
  for (const auto& r : off) {
    off_seeds.insert(r[t.Col("seed")]);
    EXPECT_EQ(r[t.Col("safety.beta")], "") << "the off trial stands for every beta";
  }
  EXPECT_EQ(off_seeds, (std::multiset<std::string>{"1", "2", "3"}));
  EXPECT_NE(err_.find("skystop experiment: 9 trials in"), std::string::npos) << err_;
  int k_off = 0, k_on = 0;
  for (const auto& r : off) k_off += r[t.Col("outcome")] == "success";
  for (const auto& r : on) k_on += r[t.Col("outcome")] == "success";
  const std::string md = Slurp(out_ + "/report.md");
  EXPECT_NE(md.find(" 9 trials in this report"), std::string::npos);
  // Table I: the interval from the 3 distinct off trials (not 6 copies), n 3 and 6.
  const std::string t1_off = LineOf(md, "| off (no safety) |"), t1_on = LineOf(md, "| on (the paper's method) |");
  EXPECT_NE(t1_off.find("| " + WilsonText(k_off, 3) + " |"), std::string::npos) << t1_off;
  EXPECT_EQ(t1_off.substr(t1_off.size() - 5), "| 3 |") << t1_off;
  EXPECT_NE(t1_on.find("| " + WilsonText(k_on, 6) + " |"), std::string::npos) << t1_on;
  EXPECT_EQ(t1_on.substr(t1_on.size() - 5), "| 6 |") << t1_on;
  // The sweep table shows off once, for any beta; the outcomes table counts 3 and 6.
  const std::string sweep = md.substr(md.find("## Parameter sweep"), md.find("## Table I") - md.find("## Parameter sweep"));
  EXPECT_NE(sweep.find("| lane | off | *any* | 3 |"), std::string::npos) << sweep;
  EXPECT_EQ(sweep.find("| lane | off | 0."), std::string::npos) << sweep;
  EXPECT_NE(sweep.find("| lane | on | 0.2 | 3 |"), std::string::npos) << sweep;
  EXPECT_NE(sweep.find("| lane | on | 0.4 | 3 |"), std::string::npos) << sweep;
  for (const auto& [mode, n] : std::map<std::string, int>{{"off", 3}, {"on", 6}}) {
    std::istringstream f(LineOf(md.substr(md.find("## Outcomes")), "| lane | " + mode + " |"));
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(f, cell, '|')) cells.push_back(cell);
    ASSERT_GE(cells.size(), 7u) << mode;
    EXPECT_EQ(std::stoi(cells[3]) + std::stoi(cells[4]) + std::stoi(cells[5]) + std::stoi(cells[6]), n) << mode;
  }
}

// --shard, report's merge and --resume give what the unsharded, uninterrupted run gives.
TEST_F(SweepOnce, ShardsMergeAndAnInterruptedRunResumesToTheWholeRun) {
  const std::string s0 = dir_->path() + "/s0", s1 = dir_->path() + "/s1", merged = dir_->path() + "/merged";
  ASSERT_EQ(RunSkystop(Args({"--shard", "0/2", "--jobs", "2", "--quiet", "--out", s0})).code, 0);
  ASSERT_EQ(RunSkystop(Args({"--shard", "1/2", "--jobs", "2", "--quiet", "--out", s1})).code, 0);
  EXPECT_EQ(RowsOf(ReadCsv(s0 + "/trials.csv"), "off").size() + RowsOf(ReadCsv(s1 + "/trials.csv"), "off").size(), 3u);
  const Result m = RunSkystop({"report", s1, s0, "--out", merged});
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Slurp(merged + "/trials.csv"), Slurp(out_ + "/trials.csv"));
  EXPECT_EQ(StopsWithoutClock(merged + "/stops.csv"), StopsWithoutClock(out_ + "/stops.csv"));
  const std::string a = dir_->path() + "/interrupted";
  const Result cut = RunSkystop(Args({"--jobs", "1", "--quiet", "--out", a}), {"SKYSTOP_TEST_SIGINT_AFTER_TRIALS=4"});
  ASSERT_EQ(cut.code, 130) << cut.err;
  EXPECT_NE(cut.err.find("4 of 9 trials are kept"), std::string::npos) << cut.err;
  ASSERT_EQ(RunSkystop(Args({"--jobs", "1", "--quiet", "--out", a, "--resume"})).code, 0);
  EXPECT_EQ(Slurp(a + "/trials.csv"), Slurp(out_ + "/trials.csv"));
  EXPECT_EQ(StopsWithoutClock(a + "/stops.csv"), StopsWithoutClock(out_ + "/stops.csv"));
}

// A directory written before (a copy of each off trial at every grid point, every cell
// filled) reads as the new one: report keeps one copy, empties its cell, counts it once.
TEST_F(SweepOnce, AnOlderDirectoryWithACopyAtEveryPointReadsAsTheNewOne) {
  const std::string old = dir_->path() + "/old", conv = dir_->path() + "/converted";
  fs::copy(out_, old, fs::copy_options::recursive);
  const Csv t = ReadCsv(out_ + "/trials.csv");
  const int cs = t.Col("safety"), cb = t.Col("safety.beta");
  std::string text;
  for (const auto& h : t.header) text += (text.empty() ? "" : ",") + h;
  text += "\n";
  for (const char* beta : {"0.2", "0.4"})  // the old order: grid point, mode, seed
    for (const auto& r : t.rows) {
      if (r[cs] == "on" && r[cb] != beta) continue;
      std::vector<std::string> row = r;
      row[cb] = beta;
      for (size_t i = 0; i < row.size(); ++i) text += (i ? "," : "") + row[i];
      text += "\n";
    }
  std::ofstream(old + "/trials.csv") << text;
  ASSERT_EQ(ReadCsv(old + "/trials.csv").rows.size(), 12u);
  const Result r = RunSkystop({"report", old, "--out", conv});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(conv + "/trials.csv"), Slurp(out_ + "/trials.csv"));
  auto tables = [](const std::string& md) { return md.substr(md.find("## Parameter sweep"), md.find("## Figures") - md.find("## Parameter sweep")); };
  EXPECT_EQ(tables(Slurp(conv + "/report.md")), tables(Slurp(out_ + "/report.md")));
  // An empty cell where the mode reads the key is refused, naming the file, line and column.
  std::string bad = Slurp(out_ + "/trials.csv");
  const size_t on = bad.find(",0.2\n");
  bad.replace(on, 5, ",\n");
  std::ofstream(old + "/trials.csv") << bad;
  ExpectBadInput(RunSkystop({"report", old, "--out", dir_->path() + "/bad"}), {"trials.csv:", "column 'safety.beta'"});
}

// What lets `off` fly once: no safety.* key changes an `off` trial. Each safety key set to
// another value in its range, the `off` summary is the default's but for its `overrides`.
TEST(SweepOnceRule, NoSafetyKeyChangesAnOffTrial) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kWorld);
  auto summary = [&](const std::vector<std::string>& sets, const std::string& mode = "off") {
    std::vector<std::string> a = {"run", "--world", world, "--safety", mode, "--seed", "1", "--json"};
    for (const std::string& s : sets) a.insert(a.end(), {"--set", s});
    const Result r = RunSkystop(a);
    EXPECT_EQ(r.code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
    j.erase("overrides");
    return j;
  };
  const nlohmann::json plain = summary({});
  ASSERT_FALSE(plain.empty());
  EXPECT_TRUE(plain["collided"].get<bool>()) << "the operator collides here without safety";
  const std::vector<std::string> sets = {
      "safety.beta=2", "safety.w1=0.5", "safety.w2=3", "safety.w3=0.2", "safety.always_stop_distance=1.5",
      "safety.path_trigger=false", "safety.envelope_range=0.5", "safety.speed_floor=2", "safety.search_radius=0.2",
      "safety.a_max=2", "safety.collision_margin=1", "safety.limiter_range=0.5", "safety.seed=99"};
  for (const std::string& s : sets) EXPECT_EQ(summary({s}), plain) << s;
  EXPECT_EQ(summary(sets), plain) << "all at once";
  // The comparison sees a change where there is one: a vehicle key changes the off trial,
  // and beta the trial of the paper's method.
  EXPECT_NE(summary({"vehicle.mass=1.6"}), plain);
  EXPECT_NE(summary({"safety.beta=2"}, "on"), summary({}, "on"));
}

}  // namespace
