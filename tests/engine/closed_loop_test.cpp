// The closed loop through Trial (real Bullet, sensor, observed map, supervisor): a timeline
// that keeps pushing at a pillar, a wall or a ceiling collides with safety off, and with
// safety on never collides, issues a stop and ends in a timeout (interfaces.md section 3).
// An open field issues no stop at all. The baselines: brake never collides in the straight
// pillar case; the limiter never collides and never stops.
#include "engine/trial.h"
#include "tests/engine/test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

namespace skystop {
namespace {

using testing::TempDir;

struct Case {
  std::string name;
  std::string obstacles;  ///< YAML list entries (each line "  - {...}")
  std::string command;    ///< the pushing timeline entry's fields, e.g. "forward: 2.0"
  std::string hit;        ///< the obstacle's name, which the collision must report
};

std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.name; }

// A hall 24 x 24 x 7 m: a ceiling box over it (underside at 6 m) unless the case brings its
// own, the goal in a far corner off every flight line.
std::string HallYaml(const Case& c, bool ceiling = true) {
  std::ostringstream y;
  y << "name: " << c.name << "\n"
    << "bounds: {min: [-12, -12, 0], max: [12, 12, 7]}\n"
    << "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
    << "goal: {position: [10, -10, 5], radius: 0.5}\n"
    << "max_time: 6\n"
    << "obstacles:\n";
  if (ceiling) y << "  - {type: box, center: [0, 0, 6.15], size: [24, 24, 0.3], name: roof}\n";
  y << c.obstacles;
  return y.str();
}

std::string TimelineYaml(const std::string& command) {
  return "type: timeline\n"
         "commands:\n"
         "  - {t: 0.0}\n"
         "  - {t: 0.5, " + command + "}\n";
}

TrialSummary Fly(const Case& c, safety::Method method, uint64_t seed = 1, bool ceiling = true) {
  TempDir dir;
  const std::string world = dir.Write("world.yaml", HallYaml(c, ceiling));
  const std::string pilot = dir.Write("pilot.yaml", TimelineYaml(c.command));
  const TrialConfig cfg = MakeTrialConfig(world, pilot, method, seed, 0.0);
  Trial trial(cfg);
  trial.RunToEnd();
  return trial.Summary();
}

const Case kPillar2{"pillar_2mps", "  - {type: cylinder, base: [4, 0, 0], radius: 0.3, height: 7, name: pillar}\n",
                    "forward: 2.0", "pillar"};

const Case kCases[] = {
    kPillar2,
    {"pillar_3mps", "  - {type: cylinder, base: [5, 0, 0], radius: 0.3, height: 7, name: pillar}\n",
     "forward: 3.0", "pillar"},
    {"wall_2mps", "  - {type: box, center: [4, 0, 3], size: [0.3, 10, 6], name: wall}\n",
     "forward: 2.0", "wall"},
    {"wall_3mps", "  - {type: box, center: [5, 0, 3], size: [0.3, 10, 6], name: wall}\n",
     "forward: 3.0", "wall"},
    {"sideways_left", "  - {type: box, center: [0, 4, 3], size: [10, 0.3, 6], name: wall}\n",
     "left: 2.0", "wall"},
    {"sideways_right_pillar", "  - {type: cylinder, base: [0, -4, 0], radius: 0.3, height: 7, name: pillar}\n",
     "left: -2.0", "pillar"},
    {"backwards", "  - {type: box, center: [-4, 0, 3], size: [0.3, 10, 6], name: wall}\n",
     "forward: -2.0", "wall"},
    {"diagonal_pillar", "  - {type: cylinder, base: [3, 3, 0], radius: 0.3, height: 7, name: pillar}\n",
     "forward: 2.0, left: 2.0", "pillar"},
    {"diagonal_wall", "  - {type: box, center: [4.5, 0, 3], size: [0.3, 20, 6], name: wall}\n",
     "forward: 2.0, left: 2.0", "wall"},
    {"climb_into_ceiling", "  - {type: box, center: [0, 0, 3.65], size: [10, 10, 0.3], name: ceiling}\n",
     "up: 1.0", "ceiling"},
};

class PushingTimeline : public ::testing::TestWithParam<Case> {};

TEST_P(PushingTimeline, SafetyOffCollidesWithTheObstacle) {
  const TrialSummary s = Fly(GetParam(), safety::Method::kOff);
  EXPECT_EQ(s.outcome, "collision");
  EXPECT_TRUE(s.collided);
  EXPECT_EQ(s.collision.object, GetParam().hit);
  EXPECT_TRUE(s.stops.empty()) << "safety off must not stop";
  // Nothing intervened: the pilot's speed is the trial's.
  EXPECT_EQ(s.intervention_time_s, 0.0);
  EXPECT_NEAR(s.controlled_mean_speed_mps, s.mean_speed_mps, 1e-9);
}

TEST_P(PushingTimeline, SafetyOnStopsAndHoldsUntilTheTimeout) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const TrialSummary s = Fly(GetParam(), safety::Method::kOn, seed);
    EXPECT_FALSE(s.collided) << "hit " << s.collision.object << " at t = " << s.collision.t
                             << " (" << s.failure_mode << ")";
    EXPECT_EQ(s.outcome, "timeout");
    EXPECT_FALSE(s.stops.empty()) << "no stop was issued";
    for (const StopEvent& e : s.stops) {
      EXPECT_TRUE(e.record.kind == "escape" || e.record.kind == "fallback") << e.record.kind;
    }
    // Held at the obstacle until the timeout: most of the trial is intervention, and the
    // speed under the pilot's control (the approach) is above the whole trial's.
    EXPECT_GT(s.intervention_time_s, 0.5 * s.time_s);
    EXPECT_LT(s.intervention_time_s, s.time_s);
    EXPECT_GT(s.controlled_mean_speed_mps, s.mean_speed_mps);
    // Where the stops' time went adds up to the intervention time; the sticks were never
    // centred, so the hold is all "before the sticks were centred" and nothing was handed back.
    double booked = 0;
    for (const StopEvent& e : s.stops) booked += e.cost.TotalS();
    EXPECT_NEAR(booked, s.intervention_time_s, 1e-6);
    const StopCost& last = s.stops.back().cost;
    EXPECT_GT(last.stop_s, 0.0);
    EXPECT_GT(last.await_neutral_s, 0.0);
    EXPECT_EQ(last.recovery_s, 0.0);
    EXPECT_EQ(last.refused_s, 0.0);
    EXPECT_FALSE(std::isfinite(last.handback_t));
  }
}

// Push at the pillar, let go, push at it again (refused), let go, back away (handed back):
// each phase of the stop's cost is booked where it happened.
TEST(StopCost, PhasesFollowTheSticks) {
  TempDir dir;
  Case c = kPillar2;
  std::string world = HallYaml(c);
  world.replace(world.find("max_time: 6"), 11, "max_time: 9");
  const std::string w = dir.Write("world.yaml", world);
  const std::string pilot = dir.Write("pilot.yaml",
                                      "type: timeline\n"
                                      "commands:\n"
                                      "  - {t: 0.0}\n"
                                      "  - {t: 0.5, forward: 2.0}\n"
                                      "  - {t: 3.5}\n"
                                      "  - {t: 4.5, forward: 1.0}\n"
                                      "  - {t: 5.5}\n"
                                      "  - {t: 6.5, forward: -1.0}\n");
  Trial trial(MakeTrialConfig(w, pilot, safety::Method::kOn, 1, 0.0));
  trial.RunToEnd();
  const TrialSummary& s = trial.Summary();
  ASSERT_FALSE(s.collided);
  ASSERT_EQ(s.stops.size(), 1u);
  const StopCost& k = s.stops[0].cost;
  EXPECT_GT(k.stop_s, 0.1);
  EXPECT_GT(k.await_neutral_s, 0.3);              // pushing until 3.5 s
  EXPECT_NEAR(k.refused_s, 1.0, 0.01);            // 4.5 .. 5.5 s
  EXPECT_EQ(k.refusals, 1);
  EXPECT_NEAR(k.recovery_s, 2.0, 0.01);           // 3.5 .. 4.5 and 5.5 .. 6.5 s
  EXPECT_NEAR(k.handback_t, 6.5, 0.01);
  EXPECT_NEAR(k.TotalS(), s.intervention_time_s, 1e-6);
  EXPECT_FALSE(k.restop);
}

INSTANTIATE_TEST_SUITE_P(Hall, PushingTimeline, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// Stopped at 1.9 m/s in front of the pillar, then eased towards it at 0.5 m/s: judged at
// 0.5 m/s the command passes and the monitor stops the vehicle again as it nears the
// pillar (a re-stop caused by the hand-back); judged at the interrupted speed it is refused.
TEST(HandBack, JudgedAtTheInterruptedSpeedNoReStop) {
  TempDir dir;
  const std::string w = dir.Write("world.yaml", HallYaml(kPillar2));
  const std::string pilot = dir.Write("pilot.yaml",
                                      "type: timeline\n"
                                      "commands:\n"
                                      "  - {t: 0.0}\n"
                                      "  - {t: 0.5, forward: 2.0}\n"
                                      "  - {t: 3.0}\n"
                                      "  - {t: 3.5, forward: 0.5}\n");
  for (const bool resume : {true, false}) {
    SCOPED_TRACE(resume ? "resume speed" : "command speed");
    TrialConfig cfg = MakeTrialConfig(w, pilot, safety::Method::kOn, 1, 0.0);
    cfg.safety.handback_resume_speed = resume;
    Trial trial(cfg);
    trial.RunToEnd();
    const TrialSummary& s = trial.Summary();
    ASSERT_FALSE(s.collided);
    ASSERT_FALSE(s.stops.empty());
    if (resume) {
      EXPECT_EQ(s.stops.size(), 1u);
      EXPECT_GT(s.stops[0].cost.refused_s, 2.0);  // 3.5 s .. the 6 s timeout
      EXPECT_FALSE(std::isfinite(s.stops[0].cost.handback_t));
    } else {
      ASSERT_EQ(s.stops.size(), 2u);
      EXPECT_TRUE(s.stops[1].cost.restop);
    }
  }
}

TEST(Baselines, BrakeNeverCollidesInTheStraightPillarCase) {
  const TrialSummary s = Fly(kPillar2, safety::Method::kBrake);
  EXPECT_FALSE(s.collided) << "hit " << s.collision.object << " at t = " << s.collision.t;
  EXPECT_EQ(s.outcome, "timeout");
  EXPECT_FALSE(s.stops.empty());
  for (const StopEvent& e : s.stops) EXPECT_EQ(e.record.kind, "fallback");
}

TEST(Baselines, LimiterNeverCollidesAndNeverStops) {
  for (const Case& c : {kPillar2, kCases[2]}) {
    SCOPED_TRACE(c.name);
    const TrialSummary s = Fly(c, safety::Method::kLimiter);
    EXPECT_FALSE(s.collided) << "hit " << s.collision.object << " at t = " << s.collision.t;
    EXPECT_EQ(s.outcome, "timeout");
    EXPECT_TRUE(s.stops.empty()) << "the limiter issued a stop";
  }
}

struct OpenCase {
  std::string name, command;
};
std::ostream& operator<<(std::ostream& os, const OpenCase& c) { return os << c.name; }

class OpenField : public ::testing::TestWithParam<OpenCase> {};

TEST_P(OpenField, LevelFlightOverGroundIssuesNoStop) {
  // No obstacles, just the ground 1.5 m below; bounds wide enough for 6 s of flight.
  Case c{GetParam().name, "", GetParam().command, ""};
  TempDir dir;
  std::string yaml = HallYaml(c, false);
  yaml.replace(yaml.find("bounds: {min: [-12, -12, 0], max: [12, 12, 7]}"),
               std::string("bounds: {min: [-12, -12, 0], max: [12, 12, 7]}").size(),
               "bounds: {min: [-30, -30, 0], max: [30, 30, 7]}");
  yaml.replace(yaml.find("obstacles:\n"), std::string("obstacles:\n").size(), "");
  yaml.replace(yaml.find("goal: {position: [10, -10, 5]"), std::string("goal: {position: [10, -10, 5]").size(),
               "goal: {position: [25, -25, 5]");
  const std::string world = dir.Write("world.yaml", yaml);
  const std::string pilot = dir.Write("pilot.yaml", TimelineYaml(c.command));
  for (const safety::Method m : {safety::Method::kOn, safety::Method::kBrake}) {
    SCOPED_TRACE(MethodName(m));
    Trial trial(MakeTrialConfig(world, pilot, m, 3, 0.0));
    trial.RunToEnd();
    const TrialSummary& s = trial.Summary();
    EXPECT_EQ(s.outcome, "timeout");
    EXPECT_FALSE(s.collided);
    EXPECT_TRUE(s.stops.empty()) << "a stop over open ground at t = " << s.stops.front().record.t;
    EXPECT_GT(s.distance_flown_m, 5.0) << "the command did not reach the vehicle";
  }
}

INSTANTIATE_TEST_SUITE_P(Ground, OpenField,
                         ::testing::Values(OpenCase{"forward_2", "forward: 2.0"},
                                           OpenCase{"forward_3", "forward: 3.0"},
                                           // Twice full stick: the paper's C_stop first stops
                                           // for the ground 1.5 m below at 4.7 m/s (docs/design.md).
                                           OpenCase{"forward_4", "forward: 4.0"},
                                           OpenCase{"left_2", "left: 2.0"},
                                           OpenCase{"diagonal", "forward: 1.5, left: -1.5, yaw_rate_deg: 10"}),
                         [](const ::testing::TestParamInfo<OpenCase>& i) { return i.param.name; });

}  // namespace
}  // namespace skystop
