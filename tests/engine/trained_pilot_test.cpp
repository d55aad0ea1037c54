// The `trained` pilot (engine/pilots.cpp): the calibrated operator model that, when the safety
// net holds it, does what the trainee guidance teaches: centres the sticks while the banner
// says "release the sticks", then pushes the way the hand-back rule accepts (the guidance's
// arrows, engine/guidance.h) nearest the way to its goal. Unit tests on a hand-made view,
// then whole trials: with no hold it flies exactly as `operator`; held at a wall it leaves
// sooner than `operator`, along accepted arrows only; the same seed gives the same summary.
#include "engine/angles.h"
#include "engine/errors.h"
#include "engine/guidance.h"
#include "engine/param_table.h"
#include "engine/pilots.h"
#include "engine/trial.h"
#include "tests/engine/test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <tuple>
#include <string>

namespace skystop {
namespace {

using testing::ShippedVehicle;
using testing::TempDir;

/// A `trained` pilot without stick noise, reaction delay or per-seed spread (as operator_test).
std::unique_ptr<Pilot> ExactTrained(const TempDir& dir) {
  return MakePilot(dir.Write("trained.yaml",
                             "type: trained\nstick_noise: 0\nreaction_time: 0\nlookahead_spread: 0\n"
                             "margin_spread: 0\nspeed_factor_min: 1\nspeed_factor_max: 1\n"),
                   1, ShippedVehicle());
}

/// A held vehicle at the origin, heading +x, goal far along +x; the guidance's verdicts are
/// `accepted` (16 sectors, sector k at world yaw 2 pi k / 16).
struct HeldView {
  World world = testing::OpenWorld();
  std::unique_ptr<WorldIndex> index;
  std::vector<int8_t> accepted = std::vector<int8_t>(kGuidanceSectors, 0);
  int asked = 0;
  PilotView View(double t, safety::Phase phase, double yaw = 0.0,
                 safety::SupervisorState state = safety::SupervisorState::kHolding) {
    world.goal_W = Eigen::Vector3d(50, 0, 1.6);
    if (!index) index = std::make_unique<WorldIndex>(world);
    PilotView v;
    v.t = t;
    v.body.p_W = Eigen::Vector3d(0, 0, 1.6);
    v.body.v_W.setZero();
    v.body.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    v.yaw = yaw;
    v.world = &world;
    v.index = index.get();
    v.safety_state = state;
    v.safety_phase = phase;
    v.handback_sectors = [this] {
      ++asked;
      return accepted;
    };
    return v;
  }
};

/// The world direction (rad) of a stick command given at heading `yaw`.
double PushYaw(const StickCommand& c, double yaw) { return std::atan2(c.left, c.forward) + yaw; }

TEST(TrainedPilot, CentresTheSticksUntilTheBannerSaysPushThenPushesTheAcceptedWayNearestItsGoal) {
  TempDir dir;
  auto pilot = ExactTrained(dir);
  EXPECT_EQ(pilot->Kind(), "trained");
  HeldView h;
  // Accepted: left (sector 4, +90 deg), back-right (sector 10, -135 deg), right-forward
  // (sector 14, -45 deg). The goal is straight ahead (+x): the nearest accepted is -45 deg.
  h.accepted[4] = h.accepted[10] = h.accepted[14] = 1;
  // Stopping and "release the sticks": every stick centred, and it does not ask the guidance.
  for (const auto& [t, phase, state] :
       {std::tuple{0.0, safety::Phase::kStopping, safety::SupervisorState::kStopping},
        std::tuple{0.04, safety::Phase::kAwaitNeutral, safety::SupervisorState::kHolding}}) {
    const StickCommand c = pilot->Command(h.View(t, phase, 0.0, state));
    EXPECT_EQ(c.forward, 0.0);
    EXPECT_EQ(c.left, 0.0);
    EXPECT_EQ(c.up, 0.0);
    EXPECT_EQ(c.yaw_rate, 0.0);
  }
  EXPECT_EQ(h.asked, 0);
  // "Push toward a green arrow": at recovery_speed_fraction (0.5) of its speed (2 m/s) along
  // the accepted sector nearest the goal's direction, without yawing.
  const StickCommand push = pilot->Command(h.View(0.08, safety::Phase::kNeutralHold));
  EXPECT_EQ(h.asked, 1);
  EXPECT_NEAR(std::hypot(push.forward, push.left), 1.0, 1e-12);
  EXPECT_NEAR(PushYaw(push, 0.0), -M_PI / 4, 1e-12);
  EXPECT_EQ(push.yaw_rate, 0.0);
  EXPECT_EQ(push.up, 0.0);
  // The stick is in the heading frame: turned 90 degrees left, the same world direction.
  auto turned = ExactTrained(dir);
  const StickCommand tp = turned->Command(h.View(0.08, safety::Phase::kNeutralHold, M_PI / 2));
  EXPECT_NEAR(WrapAngle(PushYaw(tp, M_PI / 2) + M_PI / 4), 0.0, 1e-12);
}

TEST(TrainedPilot, PassesOverAnArrowStillRefusedAfterItsGiveUpTimeAndYawsWhenNoneIsAccepted) {
  TempDir dir;
  auto pilot = ExactTrained(dir);
  HeldView h;
  h.accepted[2] = h.accepted[12] = 1;  // +45 deg and -90 deg: +45 is the nearer the goal (+x)
  double t = 0.0;
  StickCommand c = pilot->Command(h.View(t, safety::Phase::kNeutralHold));
  EXPECT_NEAR(PushYaw(c, 0.0), M_PI / 4, 1e-12);
  // Refused (the map changed under the arrow) for longer than recovery_give_up (1.5 s): it
  // lets that arrow go and pushes the next one nearest its goal (-90 deg).
  for (t = 0.04; t < 1.5; t += 0.04) {
    c = pilot->Command(h.View(t, safety::Phase::kRefused));
    EXPECT_NEAR(PushYaw(c, 0.0), M_PI / 4, 1e-12) << "t = " << t;
  }
  for (; t < 1.7; t += 0.04) c = pilot->Command(h.View(t, safety::Phase::kRefused));
  EXPECT_NEAR(PushYaw(c, 0.0), -M_PI / 2, 1e-12);
  // A new stop forgets what was passed over.
  pilot->Command(h.View(t += 0.04, safety::Phase::kStopping, 0.0, safety::SupervisorState::kStopping));
  c = pilot->Command(h.View(t += 0.04, safety::Phase::kNeutralHold));
  EXPECT_NEAR(PushYaw(c, 0.0), M_PI / 4, 1e-12);
  // Nothing accepted ("no way is clear here: yaw to look around"): sticks centred, yawing.
  h.accepted.assign(kGuidanceSectors, 0);
  c = pilot->Command(h.View(t += 0.04, safety::Phase::kNeutralHold));
  EXPECT_EQ(c.forward, 0.0);
  EXPECT_EQ(c.left, 0.0);
  EXPECT_NE(c.yaw_rate, 0.0);
}

TEST(TrainedPilot, IsTheOperatorModelSoOperatorOverridesApplyAndABadTypeNamesIt) {
  TempDir dir;
  // `--set operator.KEY=V` reaches the trained pilot: the same parameters.
  const Overrides o = ParseOverrides({"operator.recovery_speed_fraction=0.25"});
  auto pilot = MakePilot("trained", 1, ShippedVehicle(), o);
  HeldView h;
  h.accepted[0] = 1;
  StickCommand c;
  // Its reaction delay (0.25 s) passes before the push reaches the sticks.
  for (double t = 0; t < 0.6; t += 0.04) c = pilot->Command(h.View(t, safety::Phase::kNeutralHold));
  EXPECT_NEAR(std::hypot(c.forward, c.left), 0.25 * 2.0, 1e-12);
  try {
    MakePilot(dir.Write("bad.yaml", "type: trainee\n"), 1, ShippedVehicle());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trained"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- whole trials

std::string WithoutPilot(const TrialSummary& s) {
  return std::regex_replace(SummaryJson(s), std::regex("\"pilot\":\"[a-z]+\""), "\"pilot\":\"\"");
}

TrialSummary Fly(const std::string& world, const std::string& pilot, safety::Method m, uint64_t seed,
                 std::vector<TrajectoryRow>* rows = nullptr) {
  Trial trial(MakeTrialConfig(world, pilot, m, seed, 0.0));
  trial.RunToEnd();
  if (rows) *rows = trial.Trajectory();
  return trial.Summary();
}

void ExpectSameFlight(const std::string& world, safety::Method m, uint64_t seed) {
  std::vector<TrajectoryRow> a, b;
  const TrialSummary op = Fly(world, "operator", m, seed, &a);
  const TrialSummary tr = Fly(world, "trained", m, seed, &b);
  ASSERT_TRUE(op.stops.empty()) << "the case must have no stop";
  EXPECT_EQ(op.pilot, "operator");
  EXPECT_EQ(tr.pilot, "trained");
  EXPECT_EQ(WithoutPilot(op), WithoutPilot(tr));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].p, b[i].p) << "row " << i;
    ASSERT_EQ(a[i].v, b[i].v) << "row " << i;
    ASSERT_EQ(a[i].yaw, b[i].yaw) << "row " << i;
  }
}

TEST(TrainedPilot, FliesExactlyAsTheOperatorWhenNeverHeld) {
  // Safety off: no hold ever, the forest flown to its end (the operator's collision included).
  ExpectSameFlight("forest", safety::Method::kOff, 3);
  // Safety on, an arena with nothing in the way: the net watches and never stops it.
  TempDir dir;
  ExpectSameFlight(dir.Write("open.yaml",
                             "name: open\n"
                             "bounds: {min: [-5, -5, 0], max: [20, 5, 5]}\n"
                             "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
                             "goal: {position: [15, 0, 1.5], radius: 0.5}\n"
                             "max_time: 20\n"
                             "obstacles:\n"
                             "  - {type: cylinder, base: [8, 4, 0], radius: 0.2, height: 4, name: aside}\n"),
                   safety::Method::kOn, 1);
}

/// A wall across the way to the goal, open past its left end (y > 2): the operator model
/// notices the wall late, is stopped in front of it, and must find the way round.
const char kWallWorld[] =
    "name: wall_ahead\n"
    "bounds: {min: [-4, -8, 0], max: [16, 8, 5]}\n"
    "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [12, 0, 1.5], radius: 0.6}\n"
    "max_time: 40\n"
    "obstacles:\n"
    "  - {type: box, center: [5, -3, 2.5], size: [0.3, 10, 5], name: wall}\n";

double HeldS(const TrialSummary& s) {
  double h = 0;
  for (const StopEvent& e : s.stops) h += e.cost.HeldS();
  return h;
}

TEST(TrainedPilot, HeldAtAWallLeavesSoonerThanTheOperatorAlongAcceptedArrowsOnly) {
  TempDir dir;
  const std::string world = dir.Write("wall.yaml", kWallWorld);
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const TrialSummary op = Fly(world, "operator", safety::Method::kOn, seed);
    ASSERT_FALSE(op.stops.empty()) << "the case must stop the operator";
    Trial trial(MakeTrialConfig(world, "trained", safety::Method::kOn, seed, 0.0));
    int pushes = 0;
    while (!trial.Done()) {
      trial.Step();
      // A push the supervisor judged while holding: towards an arrow the guidance shows
      // accepted at this instant (the push's nearest arrow; the vehicle's heading may have
      // settled a few degrees within the pilot's reaction time, turning its stick with it).
      const safety::Phase ph = trial.supervisor().phase();
      const Eigen::Vector3d v = trial.pilot_command().v_W;
      if ((ph != safety::Phase::kNeutralHold && ph != safety::Phase::kRefused && ph != safety::Phase::kHandBack) ||
          v.head<2>().norm() < 0.05)
        continue;
      ++pushes;
      const double a = std::atan2(v.y(), v.x());
      const int k = static_cast<int>(std::lround(a / (2 * M_PI / kGuidanceSectors)) + kGuidanceSectors) % kGuidanceSectors;
      if (ph != safety::Phase::kHandBack) {
        const std::vector<int8_t> ok = HandBackSectors(trial.supervisor(), trial.map(),
                                                       trial.config().vehicle.teleop.forward_speed);
        ASSERT_EQ(ok.size(), static_cast<size_t>(kGuidanceSectors));
        EXPECT_EQ(ok[static_cast<size_t>(k)], 1) << "t = " << trial.t() << ": pushed a refused arrow";
      }
    }
    const TrialSummary tr = trial.Summary();
    EXPECT_GT(pushes, 0);
    EXPECT_FALSE(tr.collided);
    EXPECT_EQ(tr.outcome, "success");
    EXPECT_LT(HeldS(tr), HeldS(op)) << "trained " << HeldS(tr) << " s held, operator " << HeldS(op) << " s";
  }
}

TEST(TrainedPilot, TheSameSeedGivesTheSameSummary) {
  const TrialSummary a = Fly("warehouse", "trained", safety::Method::kOn, 3);
  const TrialSummary b = Fly("warehouse", "trained", safety::Method::kOn, 3);
  EXPECT_FALSE(a.stops.empty());
  EXPECT_EQ(SummaryJson(a), SummaryJson(b));
}

}  // namespace
}  // namespace skystop
