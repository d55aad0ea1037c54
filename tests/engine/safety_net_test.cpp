// The safety net's promise (interfaces.md section 3): with safety on a pilot cannot fly into
// what the sensor has observed. One regression test per class of hole an adversarial search
// found in the paper's monitor as first built (safety/README.md, "The holes an adversarial
// search found"); each case collides with safety off, and collided with safety on before the fix:
//   1. slow grazes (0.1-0.3 m/s past a pole the hull clips: C_stop's angle term lets it by),
//   2. hand-back into a creep (a correct stop, sticks released, then a creep at the obstacle),
//   3. sliding along a wall at 0.25-0.3 m/s, 5-10 degrees, forwards and backwards,
//   4. fast flight (5.5-6 m/s head-on at a wall: the 3 m search radius made the stop late),
//   5. (with 3) stops issued within the margin, which rested on the fallback by millimetres.
// And what must not get worse: open flight and a 1.5 m gap at 2 m/s issue no stop.
#include "engine/trial.h"
#include "tests/engine/test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace skystop {
namespace {

using testing::TempDir;

struct Flight {
  std::string name;
  std::string world;  ///< whole world file
  std::string pilot;  ///< whole pilot file
};
std::ostream& operator<<(std::ostream& os, const Flight& f) { return os << f.name; }

TrialSummary Fly(const Flight& f, safety::Method method, uint64_t seed = 1) {
  TempDir dir;
  const std::string world = dir.Write("world.yaml", f.world);
  const std::string pilot = dir.Write("pilot.yaml", f.pilot);
  Trial trial(MakeTrialConfig(world, pilot, method, seed, 0.0));
  trial.RunToEnd();
  return trial.Summary();
}

std::string Num(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

std::string Timeline(const std::string& entries) {
  return "type: timeline\ncommands:\n  - {t: 0.0}\n" + entries;
}

/// A body-frame command of `speed` at `deg` degrees left of `base_deg` (0 forward, 180 back).
std::string Stick(double speed, double base_deg, double deg) {
  const double a = (base_deg + deg) * M_PI / 180.0;
  return "forward: " + Num(speed * std::cos(a)) + ", left: " + Num(speed * std::sin(a));
}

// ---- 1. Slow grazes --------------------------------------------------------------------

std::string PoleWorld(double x, double y, double radius, double start_yaw_deg = 0) {
  return "name: pole\n"
         "bounds: {min: [-10, -10, 0], max: [10, 10, 5]}\n"
         "start: {position: [-2, 0, 1.5], yaw_deg: " + Num(start_yaw_deg) + "}\n"
         "goal: {position: [8, 8, 1.5], radius: 0.5}\n"
         "max_time: 16\n"
         "obstacles:\n"
         "  - {type: cylinder, base: [" + Num(x) + ", " + Num(y) + ", 0], radius: " +
         Num(radius) + ", height: 5, name: pole}\n";
}

std::vector<Flight> SlowGrazes() {
  std::vector<Flight> out;
  // The pole's surface 0.1 m off the flight line: the hull (0.155 m) clips it.
  for (const double v : {0.15, 0.3}) {
    const std::string tag = "_" + Num(v * 100) + "cmps";
    out.push_back({"forward" + tag, PoleWorld(0, 0.2, 0.1),
                   Timeline("  - {t: 0.5, forward: " + Num(v) + "}\n")});
    // Sideways: the heading is 90 degrees off the motion.
    out.push_back({"sideways" + tag, PoleWorld(0, 0.2, 0.1, -90),
                   Timeline("  - {t: 0.5, left: " + Num(v) + "}\n")});
    // Backwards.
    out.push_back({"backwards" + tag, PoleWorld(0, 0.2, 0.1, 180),
                   Timeline("  - {t: 0.5, forward: " + Num(-v) + "}\n")});
  }
  // With yaw: a slow forward arc that swings onto the pole.
  out.push_back({"forward_yawing", PoleWorld(0.0, 0.2, 0.1),
                 Timeline("  - {t: 0.5, forward: 0.2, yaw_rate_deg: 2.0}\n")});
  return out;
}

class SlowGraze : public ::testing::TestWithParam<Flight> {};

TEST_P(SlowGraze, OffHitsThePoleOnStopsShortOfIt) {
  const TrialSummary off = Fly(GetParam(), safety::Method::kOff);
  ASSERT_TRUE(off.collided) << "the case must be a collision course";
  EXPECT_EQ(off.collision.object, "pole");
  const TrialSummary on = Fly(GetParam(), safety::Method::kOn);
  EXPECT_FALSE(on.collided) << "hit " << on.collision.object << " at t = " << on.collision.t
                            << " (" << on.failure_mode << ")";
  EXPECT_GE(on.stops.size(), 1u);
  EXPECT_EQ(on.outcome, "timeout");  // held short of the pole: it keeps pushing
}

INSTANTIATE_TEST_SUITE_P(Pole, SlowGraze, ::testing::ValuesIn(SlowGrazes()),
                         [](const ::testing::TestParamInfo<Flight>& i) { return i.param.name; });

// ---- 2. Hand-back into a creep -----------------------------------------------------------

std::vector<Flight> Creeps() {
  std::vector<Flight> out;
  for (const double off : {0.15, 0.3}) {
    for (const double creep : {0.15, 0.3}) {
      const std::string world =
          "name: creep\n"
          "bounds: {min: [-10, -10, 0], max: [10, 10, 5]}\n"
          "start: {position: [-6, 0, 1.5], yaw_deg: 0}\n"
          "goal: {position: [8, 8, 1.5], radius: 0.5}\n"
          "max_time: 22\n"
          "obstacles:\n"
          "  - {type: cylinder, base: [0, " + Num(off) + ", 0], radius: 0.2, height: 5, name: pole}\n";
      // 2 m/s at the pole (a correct stop), sticks released 1.5 s, then the creep.
      const std::string pilot = Timeline("  - {t: 0.5, forward: 2.0}\n"
                                         "  - {t: 5.0, forward: 0}\n"
                                         "  - {t: 6.5, forward: " + Num(creep) + "}\n");
      out.push_back({"offset" + Num(off * 100) + "cm_creep" + Num(creep * 100) + "cmps", world, pilot});
    }
  }
  return out;
}

class HandBackIntoCreep : public ::testing::TestWithParam<Flight> {};

TEST_P(HandBackIntoCreep, TheCreepIsRefusedOrStoppedAgain) {
  const TrialSummary off = Fly(GetParam(), safety::Method::kOff);
  ASSERT_TRUE(off.collided);
  const TrialSummary on = Fly(GetParam(), safety::Method::kOn);
  EXPECT_FALSE(on.collided) << "hit " << on.collision.object << " at t = " << on.collision.t
                            << " (" << on.failure_mode << ")";
  ASSERT_GE(on.stops.size(), 1u);
  EXPECT_GT(on.stops.front().record.speed_mps, 1.5) << "the first stop is the 2 m/s approach";
  EXPECT_GT(on.min_obstacle_distance_m, 0.2) << "held short of the pole, with the margin";
}

INSTANTIATE_TEST_SUITE_P(Pole, HandBackIntoCreep, ::testing::ValuesIn(Creeps()),
                         [](const ::testing::TestParamInfo<Flight>& i) { return i.param.name; });

// ---- 3 and 5. Sliding along a wall -------------------------------------------------------

const char kWallWorld[] =
    "name: wallslide\n"
    "bounds: {min: [-12, -6, 0], max: [12, 6, 5]}\n"
    "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [10, -5, 1.5], radius: 0.5}\n"
    "max_time: 24\n"
    "obstacles:\n"
    "  - {type: box, center: [0, 0.6, 2.5], size: [24, 0.2, 5], name: wall}\n";

std::vector<Flight> Slides() {
  std::vector<Flight> out;
  for (const double deg : {5.0, 7.0, 10.0}) {
    for (const double base : {0.0, 180.0}) {
      const double v = deg == 5.0 ? 0.3 : 0.25;
      // Towards the wall (left) at `deg` degrees off the wall's direction.
      const double off = base == 0.0 ? deg : -deg;
      out.push_back({std::string(base == 0.0 ? "forward" : "backwards") + Num(deg) + "deg",
                     kWallWorld, Timeline("  - {t: 0.5, " + Stick(v, base, off) + "}\n")});
    }
  }
  return out;
}

class WallSlide : public ::testing::TestWithParam<Flight> {};

TEST_P(WallSlide, StopsWithItsMarginInsteadOfScrapingTheWall) {
  const TrialSummary off = Fly(GetParam(), safety::Method::kOff);
  ASSERT_TRUE(off.collided);
  const TrialSummary on = Fly(GetParam(), safety::Method::kOn);
  EXPECT_FALSE(on.collided) << "hit " << on.collision.object << " at t = " << on.collision.t
                            << " (" << on.failure_mode << ")";
  ASSERT_GE(on.stops.size(), 1u);
  // The stop is an escape (class 5: a stop issued near the wall used to reject every
  // candidate and rest on the fallback), and it keeps the hull clear of the wall.
  EXPECT_EQ(on.stops.front().record.kind, "escape");
  EXPECT_GT(on.min_obstacle_distance_m, 0.2);
}

INSTANTIATE_TEST_SUITE_P(Wall, WallSlide, ::testing::ValuesIn(Slides()),
                         [](const ::testing::TestParamInfo<Flight>& i) { return i.param.name; });

// ---- 4. Fast flight ----------------------------------------------------------------------

Flight FastHeadOn(double v) {
  return {"headon_" + Num(v * 10) + "dmps",
          "name: fastwall\n"
          "bounds: {min: [-30, -12, 0], max: [30, 12, 8]}\n"
          "start: {position: [-25, 0, 3.5], yaw_deg: 0}\n"
          "goal: {position: [25, -10, 1.5], radius: 0.5}\n"
          "max_time: 10\n"
          "obstacles:\n"
          "  - {type: box, center: [10, 0, 4], size: [0.3, 20, 8], name: wall}\n",
          Timeline("  - {t: 0.5, forward: " + Num(v) + "}\n")};
}

class FastFlight : public ::testing::TestWithParam<double> {};

TEST_P(FastFlight, StopsShortOfTheWallAtAnyCommandedSpeed) {
  const Flight f = FastHeadOn(GetParam());
  const TrialSummary off = Fly(f, safety::Method::kOff);
  ASSERT_TRUE(off.collided);
  for (const safety::Method m : {safety::Method::kOn, safety::Method::kBrake}) {
    SCOPED_TRACE(MethodName(m));
    const TrialSummary on = Fly(f, m);
    EXPECT_FALSE(on.collided) << "hit " << on.collision.object << " at t = " << on.collision.t
                              << " (" << on.failure_mode << ")";
    EXPECT_GT(on.min_obstacle_distance_m, 0.3);
    // The speed envelope: never faster than can be stopped within the carved range.
    EXPECT_LT(on.max_speed_mps, 6.6);
  }
}

INSTANTIATE_TEST_SUITE_P(Wall, FastFlight, ::testing::Values(5.0, 5.5, 6.0, 8.0));

// ---- What must not get worse ----------------------------------------------------------

TEST(NoNeedlessStops, ThreadingAOneAndAHalfMetreGapAtTwoMetresPerSecond) {
  // Two pillars whose surfaces are 1.5 m apart, the flight line through the middle.
  for (const double yoff : {0.0, 0.2}) {
    const Flight f{"gap",
                   "name: gap\n"
                   "bounds: {min: [-12, -8, 0], max: [12, 8, 5]}\n"
                   "start: {position: [-8, " + Num(yoff) + ", 1.5], yaw_deg: 0}\n"
                   "goal: {position: [9, " + Num(yoff) + ", 1.5], radius: 0.6}\n"
                   "max_time: 14\n"
                   "obstacles:\n"
                   "  - {type: cylinder, base: [0, 1.05, 0], radius: 0.3, height: 5, name: left}\n"
                   "  - {type: cylinder, base: [0, -1.05, 0], radius: 0.3, height: 5, name: right}\n",
                   Timeline("  - {t: 0.5, forward: 2.0}\n")};
    SCOPED_TRACE("offset " + Num(yoff));
    for (const safety::Method m : {safety::Method::kOn, safety::Method::kBrake}) {
      SCOPED_TRACE(MethodName(m));
      const TrialSummary s = Fly(f, m);
      EXPECT_EQ(s.outcome, "success");
      EXPECT_TRUE(s.stops.empty()) << "a stop at t = " << s.stops.front().record.t;
      EXPECT_GT(s.max_speed_mps, 1.9) << "the operator keeps its speed";
    }
  }
}

TEST(NoNeedlessStops, LowLevelFlightOverOpenGroundAndAlongAWallAtItsMargin) {
  // Level flight at 0.8 m over open ground, and parallel to a wall 0.6 m away at 2 m/s.
  const Flight f{"open",
                 "name: open\n"
                 "bounds: {min: [-20, -8, 0], max: [20, 8, 5]}\n"
                 "start: {position: [-16, 0, 0.8], yaw_deg: 0}\n"
                 "goal: {position: [16, 0, 0.8], radius: 0.6}\n"
                 "max_time: 20\n"
                 "obstacles:\n"
                 "  - {type: box, center: [0, 0.7, 2.5], size: [30, 0.2, 5], name: wall}\n",
                 Timeline("  - {t: 0.5, forward: 2.0}\n")};
  const TrialSummary s = Fly(f, safety::Method::kOn);
  EXPECT_EQ(s.outcome, "success");
  EXPECT_TRUE(s.stops.empty()) << "a stop at t = " << s.stops.front().record.t;
}

// ---- The falsifier's finds, kept ---------------------------------------------------------

// tests/data/safety_regressions/<case>-on/: world.yaml, pilot.yaml and the command.txt that
// `skystop falsify` wrote for a collision with safety on (found on the code before the
// safety-net fixes). Each must now fly without a collision, under the same seed and limit.
std::vector<std::string> RegressionCases() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(SKYSTOP_SAFETY_REGRESSIONS))
    if (e.is_directory()) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

class FalsifierFind : public ::testing::TestWithParam<std::string> {};

TEST_P(FalsifierFind, NoLongerCollidesWithSafetyOn) {
  const std::string dir = std::string(SKYSTOP_SAFETY_REGRESSIONS) + "/" + GetParam();
  std::ifstream in(dir + "/command.txt");
  std::string command((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(command, m, std::regex("--seed ([0-9]+) --max-time ([0-9.]+)")))
      << command;
  const uint64_t seed = std::stoull(m[1]);
  const double max_time = std::stod(m[2]);
  Trial trial(MakeTrialConfig(dir + "/world.yaml", dir + "/pilot.yaml", safety::Method::kOn,
                              seed, max_time));
  trial.RunToEnd();
  const TrialSummary& s = trial.Summary();
  EXPECT_FALSE(s.collided) << "hit " << s.collision.object << " at t = " << s.collision.t
                           << " (" << s.failure_mode << ")";
}

INSTANTIATE_TEST_SUITE_P(Corpus, FalsifierFind, ::testing::ValuesIn(RegressionCases()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
}  // namespace skystop
