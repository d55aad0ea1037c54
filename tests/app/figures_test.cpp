// The experiment report's figures (app/figures.cpp) with the real binary and gnuplot: every
// figure as PNG, SVG and PDF; C_stop typeset with its subscript; the stop scatter per arena
// with the boundary C_stop = beta at the median stop speed and the floor points apart; the
// stops lettered alike on the track and the C_stop figure; collisions marked; every mode's
// track drawn; `report --trial N` drawing any trial, flying it again when its tracks were not
// kept. The checks read the figures' data files against the experiment's own CSVs.
#include "app/figures.h"
#include "cli_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace {

using namespace skystop_test;

// Two pillars: one in the way of the first push, one in the way of the push after the
// sidestep (so the trial is stopped twice whatever compiler built it: the suite runs under
// gcc -O3 and clang's sanitizers, whose floating point differs).
const char* kLane =
    "name: lane\n"
    "bounds: {min: [-6, -5, 0], max: [8, 4, 4]}\n"
    "start: {position: [-4, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [6.5, 0, 1.5], radius: 0.8}\n"
    "max_time: 10\n"
    "obstacles:\n"
    "  - {type: cylinder, base: [0.5, 0, 0], radius: 0.3, height: 4}\n"
    "  - {type: cylinder, base: [3.5, -2.2, 0], radius: 0.5, height: 4}\n";
const char* kPush = "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n";
// Pushes into the first pillar, lets go, sidesteps and pushes on into the second: stopped
// twice with safety, into the first pillar without.
const char* kZigzag =
    "type: timeline\ncommands:\n  - {t: 0.3, forward: 2.0}\n  - {t: 2.5, forward: 0}\n"
    "  - {t: 3.0, left: -1.5}\n  - {t: 4.5, forward: 2.0}\n";

/// Data rows of a whitespace-separated plot data file (comments skipped; quoted fields kept
/// whole, without their quotes).
std::vector<std::vector<std::string>> ReadDat(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(Slurp(path));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    for (size_t i = 0; i < line.size();) {
      if (line[i] == ' ') {
        ++i;
        continue;
      }
      if (line[i] == '"') {
        const size_t j = line.find('"', i + 1);
        f.push_back(line.substr(i + 1, j - i - 1));
        i = j + 1;
      } else {
        const size_t j = std::min(line.find(' ', i), line.size());
        f.push_back(line.substr(i, j - i));
        i = j;
      }
    }
    rows.push_back(f);
  }
  return rows;
}

void ExpectThreeFormats(const std::string& plots, const std::string& name) {
  const std::string png = Slurp(plots + "/" + name + ".png"), svg = Slurp(plots + "/" + name + ".svg"),
                    pdf = Slurp(plots + "/" + name + ".pdf");
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name << ".png";
  EXPECT_NE(svg.find("<svg"), std::string::npos) << name << ".svg";
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-") << name << ".pdf";
}

class Figures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    world_ = dir_->Write("lane.yaml", kLane);
    pilot_ = dir_->Write("zigzag.yaml", kZigzag);
    out_ = dir_->path() + "/exp";
    // The timeline collides without safety and is stopped twice with it.
    const Result r = RunSkystop({"experiment", "--worlds", world_, "--trials", "3", "--safety", "off,on,brake",
                                 "--pilot", pilot_, "--seed", "5", "--jobs", "2", "--quiet", "--out", out_});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static TempDir* dir_;
  static std::string world_, pilot_, out_;
};
TempDir* Figures::dir_ = nullptr;
std::string Figures::world_, Figures::pilot_, Figures::out_;

TEST_F(Figures, EveryFigureIsWrittenAsPngSvgAndPdfWithCStopSubscripted) {
  const std::string plots = out_ + "/plots";
  for (const char* f : {"success_speed", "stop_cost", "stop_scatter_lane", "track_lane_trial1", "cstop_lane_trial1"})
    ExpectThreeFormats(plots, f);
  EXPECT_EQ(Slurp(plots + "/gnuplot.log"), "") << "gnuplot warned";
  const std::string gp = Slurp(plots + "/plots.gp");
  // "C_stop" in enhanced text is C, subscript s, "top": every label writes C_{stop}.
  EXPECT_EQ(gp.find("C_stop"), std::string::npos);
  EXPECT_NE(gp.find("C_{stop} over time"), std::string::npos);
  const std::string md = Slurp(out_ + "/report.md");
  for (const char* f : {"plots/stop_scatter_lane.png", "plots/track_lane_trial1.png", "plots/cstop_lane_trial1.png"})
    EXPECT_NE(md.find(f), std::string::npos) << f;
}

TEST_F(Figures, StopsAreLetteredAlikeOnTheTrackAndTheCStopFigureAndMarkedByRule) {
  const Csv stops = ReadCsv(out_ + "/stops.csv");
  const int ss = stops.Col("safety"), sd = stops.Col("seed"), st = stops.Col("t"), sg = stops.Col("trigger"),
            sx = stops.Col("x");
  ASSERT_GE(stops.Col("trigger_z"), 0);
  std::vector<std::vector<std::string>> mine;  // trial 1 (seed 5) under on, in time order
  for (const auto& r : stops.rows)
    if (r[ss] == "on" && r[sd] == "5") mine.push_back(r);
  std::sort(mine.begin(), mine.end(), [&](const auto& a, const auto& b) { return std::stod(a[st]) < std::stod(b[st]); });
  ASSERT_GE(mine.size(), 2u) << "the zigzag pilot is stopped more than once";
  const auto track = ReadDat(out_ + "/plots/data/lane_trial1-stops-on.dat");
  ASSERT_EQ(track.size(), mine.size());
  std::map<std::string, std::string> rule_of;  // letter -> trigger
  for (size_t i = 0; i < mine.size(); ++i) {
    const std::string letter(1, static_cast<char>('A' + i));
    EXPECT_EQ(track[i][2], letter);
    EXPECT_NEAR(std::stod(track[i][0]), std::stod(mine[i][sx]), 1e-3);
    rule_of[letter] = mine[i][sg];
  }
  // The C_stop figure: the same letters at the same times, split by the rule that fired.
  std::set<std::string> seen;
  for (const char* file : {"lane_trial1-cstop-stops.dat", "lane_trial1-cstop-rule.dat"}) {
    const std::string path = out_ + "/plots/data/" + file;
    if (!fs::exists(path)) continue;
    const bool by_c_stop = std::string(file).find("rule") == std::string::npos;
    for (const auto& row : ReadDat(path)) {
      const std::string& letter = row[2];
      ASSERT_TRUE(rule_of.count(letter)) << letter;
      EXPECT_EQ(rule_of[letter] == "c_stop", by_c_stop) << letter << " fired by " << rule_of[letter];
      EXPECT_NEAR(std::stod(row[0]), std::stod(mine[letter[0] - 'A'][st]), 1e-3);
      seen.insert(letter);
    }
  }
  EXPECT_EQ(seen.size(), mine.size());
}

TEST_F(Figures, EveryModeIsDrawnAndTheCollisionIsMarkedWhereTheTrackEnds) {
  const std::string gp = Slurp(out_ + "/plots/plots.gp");
  for (const char* m : {"title 'safety off'", "title 'safety on'", "title 'safety brake'"})
    EXPECT_NE(gp.find(m), std::string::npos) << m;
  const Csv trials = ReadCsv(out_ + "/trials.csv");
  std::string object;
  for (const auto& r : trials.rows)
    if (r[trials.Col("safety")] == "off" && r[trials.Col("seed")] == "5") object = r[trials.Col("collision_object")];
  ASSERT_FALSE(object.empty()) << "the zigzag pilot collides without safety";
  const auto marks = ReadDat(out_ + "/plots/data/lane_trial1-collisions.dat");
  ASSERT_EQ(marks.size(), 1u) << "one collision in trial 1 (off)";
  EXPECT_EQ(marks[0][2], "collision (off): " + object);
  const Csv off = ReadCsv(out_ + "/tracks/lane-5-off-traj.csv");
  EXPECT_NEAR(std::stod(marks[0][0]), std::stod(off.rows.back()[off.Col("x")]), 1e-3);
  EXPECT_NEAR(std::stod(marks[0][1]), std::stod(off.rows.back()[off.Col("y")]), 1e-3);
}

TEST_F(Figures, ScatterKeepsFloorPointsApartAndDrawsBetaAtTheMedianStopSpeed) {
  // No-stop samples: every 5th monitoring row of the tracks of the modes that stop, split
  // by the height of their C_stop point.
  size_t floor = 0, rest = 0;
  for (const char* mode : {"on", "brake"}) {
    const Csv t = ReadCsv(out_ + "/tracks/lane-5-" + std::string(mode) + "-traj.csv");
    const int st = t.Col("safety_state"), td = t.Col("c_stop_point_distance"), tz = t.Col("c_stop_point_z");
    ASSERT_GE(tz, 0);
    for (size_t i = 0; i < t.rows.size(); i += 5) {
      if (t.rows[i][st] != "monitoring" || t.rows[i][td] == "nan") continue;
      (std::stod(t.rows[i][tz]) < 0.25 ? floor : rest)++;
    }
  }
  const std::string dd = out_ + "/plots/data/stop_scatter_lane";
  EXPECT_GT(floor, 0u) << "flying at 1.5 m, the floor ahead is sometimes the least C_stop";
  EXPECT_EQ(ReadDat(dd + "-nostop-floor.dat").size(), floor);
  EXPECT_EQ(ReadDat(dd + "-nostop.dat").size(), rest);
  // Stops: by rule, and floor points apart, all of the stops of on and brake in the world.
  const Csv stops = ReadCsv(out_ + "/stops.csv");
  size_t drawn = 0;
  for (const char* s : {"-c_stop.dat", "-always.dat", "-path.dat", "-floor-stop.dat"})
    if (fs::exists(dd + s)) drawn += ReadDat(dd + s).size();
  EXPECT_EQ(drawn, stops.rows.size());
  // The boundary: the shipped beta and weights at the median stop speed.
  std::vector<double> v;
  for (const auto& r : stops.rows) v.push_back(std::stod(r[stops.Col("speed_mps")]));
  std::sort(v.begin(), v.end());
  const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  char want[96];
  std::snprintf(want, sizeof want, "C_{stop} = β at |v| = %.2f m/s (median stop speed)", median);
  const std::string gp = Slurp(out_ + "/plots/plots.gp");
  EXPECT_NE(gp.find(want), std::string::npos) << want;
  EXPECT_NE(gp.find("(0.300000 + 0.400000 * "), std::string::npos) << "beta 0.3, w2 0.4 as shipped";
}

TEST_F(Figures, ReportTrialNDrawsATrialWhoseTracksWereNotKeptByFlyingItAgain) {
  TempDir d;
  const std::string out = d.path() + "/drawn";
  ASSERT_FALSE(fs::exists(out_ + "/tracks/lane-7-on-traj.csv")) << "only trial 1's tracks are kept";
  const Result r = RunSkystop({"report", out_, "--out", out, "--trial", "3"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("differs"), std::string::npos) << "flown again, it is the same trial: " << r.err;
  for (const char* f : {"track_lane_trial1", "track_lane_trial3", "cstop_lane_trial3"}) ExpectThreeFormats(out + "/plots", f);
  for (const char* m : {"off", "on", "brake"})
    EXPECT_TRUE(fs::exists(out + "/tracks/lane-7-" + std::string(m) + "-traj.csv")) << m;
  // Its stops are the experiment's stops of seed 7.
  const Csv stops = ReadCsv(out_ + "/stops.csv");
  size_t n = 0;
  for (const auto& row : stops.rows) n += row[stops.Col("safety")] == "on" && row[stops.Col("seed")] == "7";
  EXPECT_EQ(ReadDat(out + "/plots/data/lane_trial3-stops-on.dat").size(), n);
  // Regenerated without --trial, the report leaves no figure of trial 3 behind.
  ASSERT_EQ(RunSkystop({"report", out, "--out", out}).code, 0);
  EXPECT_TRUE(fs::exists(out + "/plots/track_lane_trial1.png"));
  EXPECT_FALSE(fs::exists(out + "/plots/track_lane_trial3.png"));
  // A trial that flies differently now (here: trials.csv edited) is drawn as flown now, with
  // a warning that says so.
  const std::string tampered = d.path() + "/tampered";
  fs::copy(out_, tampered, fs::copy_options::recursive);
  Csv t = ReadCsv(tampered + "/trials.csv");
  std::string text;
  for (const auto& h : t.header) text += (text.empty() ? "" : ",") + h;
  text += "\n";
  for (auto row : t.rows) {
    if (row[t.Col("safety")] == "on" && row[t.Col("seed")] == "7") row[t.Col("time_s")] = "1.234";
    std::string line;
    for (const auto& f : row) line += (line.empty() ? "" : ",") + f;
    text += line + "\n";
  }
  std::ofstream(tampered + "/trials.csv", std::ios::binary) << text;
  const Result warned = RunSkystop({"report", tampered, "--out", tampered, "--trial", "3"});
  ASSERT_EQ(warned.code, 0) << warned.err;
  EXPECT_NE(warned.err.find("lane seed 7 under on, flown again to draw it, differs from trials.csv"), std::string::npos)
      << warned.err;
  EXPECT_EQ(warned.err.find("under off, flown again"), std::string::npos) << "only the edited row differs";
  // A trial the experiment did not fly is refused, and nothing is written.
  const std::string md = Slurp(out + "/report.md");
  const Result bad = RunSkystop({"report", out, "--out", out, "--trial", "4"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--trial: expected a trial in [1, 3], got 4"), std::string::npos) << bad.err;
  EXPECT_EQ(Slurp(out + "/report.md"), md);
}

TEST(FiguresSweep, BoundaryUsesTheFirstGridPointsBeta) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kLane), pilot = d.Write("push.yaml", kPush);
  const std::string out = d.path() + "/sweep";
  const Result r = RunSkystop({"experiment", "--worlds", world, "--trials", "1", "--safety", "on", "--pilot", pilot,
                               "--quiet", "--sweep", "safety.beta=0.2,0.5", "--set", "safety.w2=0.5", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string gp = Slurp(out + "/plots/plots.gp");
  EXPECT_NE(gp.find("(0.200000 + 0.500000 * "), std::string::npos) << "beta 0.2 (first point), w2 0.5 (--set)";
  EXPECT_NE(gp.find("β = 0.200"), std::string::npos);
  ExpectThreeFormats(out + "/plots", "sweep_safety_beta");
}

// Issue 26: the sweep plot draws each point's 95 % interval (Wilson for the rates, Student's t
// for the means, from the distinct trials of trials.csv), names the key by its name and unit
// from the parameter table, and draws `off` (which reads no safety key) once, as a band.
TEST(FiguresSweep, EachPointCarriesIts95IntervalAndTheAxisItsNameAndUnit) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kLane);
  const std::string out = d.path() + "/sweep";
  const Result r = RunSkystop({"experiment", "--worlds", world, "--trials", "3", "--safety", "off,on", "--pilot",
                               "operator", "--quiet", "--jobs", "2", "--sweep", "safety.beta=0.4,0.2", "--sweep",
                               "safety.always_stop_distance=0.3,0.5", "--out", out});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string gp = Slurp(out + "/plots/plots.gp");
  EXPECT_NE(gp.find("set xlabel 'beta (dimensionless)'"), std::string::npos) << gp.substr(0, 600);
  EXPECT_NE(gp.find("set xlabel 'always stop distance (m)'"), std::string::npos);
  EXPECT_EQ(gp.find("set xlabel 'safety"), std::string::npos) << "the raw key as the axis label";
  EXPECT_NE(gp.find("with yerrorbars"), std::string::npos);
  EXPECT_NE(gp.find("title 'lane/off (flown once: does not read safety.beta)'"), std::string::npos);
  ExpectThreeFormats(out + "/plots", "sweep_safety_always_stop_distance");
  const Csv t = ReadCsv(out + "/trials.csv");
  const int cs = t.Col("safety"), cb = t.Col("safety.beta"), co = t.Col("outcome"), cv = t.Col("mean_speed_mps");
  // on, per beta (pooled over the other key): n 6, the rates' Wilson and the speed's t interval.
  const auto on = ReadDat(out + "/plots/data/sweep_safety_beta-lane-on.dat");
  ASSERT_EQ(on.size(), 2u);
  EXPECT_EQ(on[0][0], "0.2") << "values in increasing order";
  for (const auto& row : on) {
    std::vector<double> v;
    int k = 0;
    for (const auto& tr : t.rows) {
      if (tr[cs] != "on" || tr[cb] != row[0]) continue;
      k += tr[co] == "success";
      v.push_back(std::stod(tr[cv]));
    }
    ASSERT_EQ(v.size(), 6u);
    EXPECT_EQ(row[1], "6");
    const double z = 1.959964, n = 6, p = k / n, c = (p + z * z / (2 * n)) / (1 + z * z / n);
    const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
    EXPECT_NEAR(std::stod(row[2]), 100 * p, 0.01);
    EXPECT_NEAR(std::stod(row[3]), 100 * std::max(0.0, c - h), 0.01);
    EXPECT_NEAR(std::stod(row[4]), 100 * std::min(1.0, c + h), 0.01);
    double mean = 0, ss = 0;
    for (double x : v) mean += x / v.size();
    for (double x : v) ss += (x - mean) * (x - mean);
    const double half = 2.571 * std::sqrt(ss / 5 / 6);  // t(0.975, 5 degrees of freedom)
    EXPECT_NEAR(std::stod(row[8]), mean, 1e-3);
    EXPECT_NEAR(std::stod(row[9]), std::max(0.0, mean - half), 1e-3);
    EXPECT_NEAR(std::stod(row[10]), mean + half, 1e-3);
  }
  // off: its 3 trials once, drawn across the axis (the same figures at both ends).
  const auto off = ReadDat(out + "/plots/data/sweep_safety_beta-lane-off.dat");
  ASSERT_EQ(off.size(), 2u);
  EXPECT_EQ(off[0][1], "3");
  EXPECT_EQ(std::vector<std::string>(off[0].begin() + 1, off[0].end()),
            std::vector<std::string>(off[1].begin() + 1, off[1].end()));
}

TEST(FiguresText, UserTextPrintsAsItselfInEnhancedMode) {
  using skystop::app::GnuplotText;
  EXPECT_EQ(GnuplotText("my_world"), "my\\_world");
  EXPECT_EQ(GnuplotText("a^b{c}"), "a\\^b\\{c\\}");
  EXPECT_EQ(GnuplotText("it's"), "it''s");
}

TEST(FiguresText, TrackNamesParseWithDashesInTheWorldName) {
  std::string w, m;
  long long s = 0;
  ASSERT_TRUE(skystop::app::ParseTrackName("a-b-12-on-traj.csv", &w, &s, &m));
  EXPECT_EQ(w, "a-b");
  EXPECT_EQ(s, 12);
  EXPECT_EQ(m, "on");
  EXPECT_FALSE(skystop::app::ParseTrackName("lane-x-on-traj.csv", &w, &s, &m));
  EXPECT_FALSE(skystop::app::ParseTrackName("lane-5-on-queried.csv", &w, &s, &m));
}

}  // namespace
