// The operator model's behaviours, one at a time (engine/pilots.cpp, OperatorParams): it
// dodges towards the freer side of what blocks it, recovers after a stop by yawing in place
// to a free heading and pushing along it (and looks elsewhere when still held), slows for
// heading errors and route turns, and steadies the sticks near the goal. The operator here
// has no stick noise, no reaction delay and no per-seed spread, so each command is exactly
// what its parameters say.
#include "engine/errors.h"
#include "engine/pilots.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace skystop {
namespace {

using testing::ShippedVehicle;

/// An exact operator: the shipped model without noise, delay or spread.
std::unique_ptr<Pilot> ExactOperator(const Overrides& extra = {}) {
  const std::string path = (std::filesystem::temp_directory_path() / "skystop_exact_operator.yaml").string();
  std::ofstream(path) << "type: operator\nstick_noise: 0\nreaction_time: 0\nlookahead_spread: 0\n"
                         "margin_spread: 0\nspeed_factor_min: 1\nspeed_factor_max: 1\n";
  return MakePilot(path, 1, ShippedVehicle(), extra);
}

Obstacle Pillar(double x, double y, double r, const std::string& name) {
  Obstacle o;
  o.type = Obstacle::Type::kCylinder;
  o.origin_W = Eigen::Vector3d(x, y, 0);
  o.radius = r;
  o.height = 4;
  o.name = name;
  return o;
}

/// A world, its index and the view of a vehicle at p moving at v with heading yaw.
struct Scene {
  World world;
  std::unique_ptr<WorldIndex> index;
  PilotView View(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double yaw, double t = 0.0,
                 safety::SupervisorState state = safety::SupervisorState::kMonitoring) {
    if (!index) index = std::make_unique<WorldIndex>(world);
    PilotView view;
    view.t = t;
    view.body.p_W = p;
    view.body.v_W = v;
    view.body.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    view.yaw = yaw;
    view.world = &world;
    view.index = index.get();
    view.safety_state = state;
    return view;
  }
};

Scene Open(const Eigen::Vector3d& goal) {
  Scene s;
  s.world = testing::OpenWorld();
  s.world.goal_W = goal;
  return s;
}

TEST(Operator, FliesStraightAtCruiseSpeedWhenNothingIsInTheWay) {
  Scene s = Open(Eigen::Vector3d(50, 0, 1.6));
  auto op = ExactOperator();
  const StickCommand c = op->Command(s.View({0, 0, 1.6}, {2, 0, 0}, 0.0));
  EXPECT_DOUBLE_EQ(c.forward, 2.0);  // speed 2 x factor 1, no heading error
  EXPECT_DOUBLE_EQ(c.left, 0.0);
  EXPECT_DOUBLE_EQ(c.yaw_rate, 0.0);
  EXPECT_DOUBLE_EQ(c.up, 0.0);
  // Below the goal's height it climbs at climb_gain per metre, capped at full vertical stick.
  auto low = ExactOperator();
  EXPECT_DOUBLE_EQ(low->Command(s.View({0, 0, 1.3}, {2, 0, 0}, 0.0)).up, 1.2 * (1.6 - 1.3));
  auto lower = ExactOperator();
  EXPECT_DOUBLE_EQ(lower->Command(s.View({0, 0, 0.5}, {2, 0, 0}, 0.0)).up, 1.0);
}

TEST(Operator, DodgesTowardsTheFreerSideOfWhatBlocksItsPath) {
  for (int side : {1, -1}) {
    SCOPED_TRACE(side);
    Scene s = Open(Eigen::Vector3d(50, 0, 1.6));
    s.world.obstacles = {Pillar(1.8, 0.0, 0.3, "ahead"), Pillar(1.8, -side * 1.0, 0.3, "beside")};
    auto op = ExactOperator();
    const StickCommand c = op->Command(s.View({0, 0, 1.6}, {2, 0, 0}, 0.0));
    // Lateral stick and heading both towards the open side (left is +y).
    EXPECT_GT(side * c.left, 0.1) << c.left;
    EXPECT_GT(side * c.yaw_rate, 0.0) << c.yaw_rate;
    EXPECT_LE(std::fabs(c.left), 1.5 + 1e-12);  // dodge_gain at full urgency
    // With dodge_gain 0 there is no lateral stick; the heading bias alone remains.
    auto still = ExactOperator({{"operator", "dodge_gain", "0"}});
    const StickCommand d = still->Command(s.View({0, 0, 1.6}, {2, 0, 0}, 0.0));
    EXPECT_DOUBLE_EQ(d.left, 0.0);
    EXPECT_GT(side * d.yaw_rate, 0.0);
  }
  // Beyond its lookahead (2.2 m) it does not see the pillar.
  Scene far = Open(Eigen::Vector3d(50, 0, 1.6));
  far.world.obstacles = {Pillar(3.5, 0.0, 0.3, "far")};
  auto op = ExactOperator();
  EXPECT_DOUBLE_EQ(op->Command(far.View({0, 0, 1.6}, {2, 0, 0}, 0.0)).left, 0.0);
}

TEST(Operator, AfterAStopLetsGoThenYawsInPlaceToAFreeHeadingAndPushesAlongIt) {
  Scene s = Open(Eigen::Vector3d(50, 0, 1.6));
  s.world.obstacles = {Pillar(1.2, 0.0, 0.4, "ahead")};
  auto op = ExactOperator();
  const Eigen::Vector3d p(0, 0, 1.6), rest(0, 0, 0);
  // Stopping: every stick centred.
  const StickCommand stop = op->Command(s.View(p, rest, 0.0, 0.0, safety::SupervisorState::kStopping));
  EXPECT_EQ(stop.forward, 0.0);
  EXPECT_EQ(stop.left, 0.0);
  EXPECT_EQ(stop.yaw_rate, 0.0);
  EXPECT_EQ(stop.up, 0.0);
  // Held: the goal's direction is blocked, so it turns to the nearest heading that looks
  // clear, at yaw_gain x recovery_yaw_boost per radian, capped at the teleop yaw rate.
  const double yaw_cap = ShippedVehicle().teleop.yaw_rate;
  const StickCommand held = op->Command(s.View(p, rest, 0.0, 0.04, safety::SupervisorState::kHolding));
  EXPECT_EQ(held.forward, 0.0) << "not aligned yet: no push";
  EXPECT_NEAR(std::fabs(held.yaw_rate), yaw_cap, 1e-12) << "15 degrees or more off: full yaw rate";
  const double turn = held.yaw_rate > 0 ? 1 : -1;
  // Aligned with a heading 15 degrees at a time from the goal's: it pushes at
  // recovery_speed_fraction of its speed. Find the heading it chose by turning to it.
  double heading = 0, t = 0.08;
  StickCommand c = held;
  for (int k = 0; k < 200 && c.forward == 0.0; ++k, t += 0.04) {
    heading += turn * 1.0 * M_PI / 180;
    c = op->Command(s.View(p, rest, heading, t, safety::SupervisorState::kHolding));
  }
  ASSERT_GT(c.forward, 0.0) << "it never pushed";
  EXPECT_DOUBLE_EQ(c.forward, 0.5 * 2.0);
  const double chosen = std::round(heading / (15 * M_PI / 180)) * 15;  // degrees
  EXPECT_NE(chosen, 0.0);
  EXPECT_LT(std::fabs(heading * 180 / M_PI - chosen), 0.12 * 180 / M_PI + 1.0);
  // Still held 1.5 s later (recovery_give_up): it lets go and looks elsewhere.
  StickCommand later = c;
  for (double tt = t; tt < t + 1.6; tt += 0.04)
    later = op->Command(s.View(p, rest, heading, tt, safety::SupervisorState::kHolding));
  EXPECT_EQ(later.forward, 0.0);
  EXPECT_NE(later.yaw_rate, 0.0) << "turning to another heading";
}

TEST(Operator, SlowsForHeadingErrorsAndForTheTurnAtTheNextRoutePoint) {
  Scene s = Open(Eigen::Vector3d(50, 0, 1.6));
  auto op = ExactOperator();
  // 60 degrees off the goal's direction: speed x cos(60 deg).
  const StickCommand off = op->Command(s.View({0, 0, 1.6}, {0, 0, 0}, 60 * M_PI / 180));
  EXPECT_NEAR(off.forward, 2.0 * 0.5, 1e-12);
  // 120 degrees off: the floor, turn_speed_floor.
  auto op2 = ExactOperator();
  EXPECT_NEAR(op2->Command(s.View({0, 0, 1.6}, {0, 0, 0}, 120 * M_PI / 180)).forward, 2.0 * 0.35, 1e-12);
  // A right-angle route turn 2 m ahead (within turn_anticipation 2.5 m):
  // max(route_turn_min_speed, speed (1 - route_turn_slowdown)) = max(0.5, 0.8).
  Scene r = Open(Eigen::Vector3d(5, 20, 1.6));
  r.world.route = {Eigen::Vector3d(5, 0, 1.6), Eigen::Vector3d(5, 10, 1.6)};
  auto op3 = ExactOperator();
  EXPECT_NEAR(op3->Command(r.View({3, 0, 1.6}, {2, 0, 0}, 0.0)).forward, 0.8, 1e-12);
  // 4 m before it, beyond the anticipation distance: full speed.
  auto op4 = ExactOperator();
  EXPECT_NEAR(op4->Command(r.View({1, 0, 1.6}, {2, 0, 0}, 0.0)).forward, 2.0, 1e-12);
}

TEST(Operator, SteadiesTheSticksAndCancelsDriftNearTheGoal) {
  Scene s = Open(Eigen::Vector3d(1.0, 0, 1.6));
  auto op = ExactOperator();
  // 1 m from the goal, drifting left at 0.5 m/s: speed capped at 0.3 + 0.8 x 1, and the
  // lateral stick cancels (1 - focus) x goal_drift_gain of the drift, focus = 1 / 3.
  const StickCommand c = op->Command(s.View({0, 0, 1.6}, {0.5, 0.5, 0}, 0.0));
  EXPECT_NEAR(c.forward, 1.1, 1e-12);
  EXPECT_NEAR(c.left, -(1.0 - 1.0 / 3.0) * 1.2 * 0.5, 1e-12);
  // Far from the goal there is nothing to cancel.
  Scene far = Open(Eigen::Vector3d(30, 0, 1.6));
  auto op2 = ExactOperator();
  EXPECT_DOUBLE_EQ(op2->Command(far.View({0, 0, 1.6}, {0.5, 0.5, 0}, 0.0)).left, 0.0);
}

TEST(Operator, BehaviourConstantsAreRefusedOutOfRangeAndOutOfOrder) {
  const VehicleParams vp = ShippedVehicle();
  const std::string path = (std::filesystem::temp_directory_path() / "skystop_bad_operator.yaml").string();
  std::ofstream(path) << "type: operator\nspeed_factor_min: 1.2\nspeed_factor_max: 1.0\n";
  try {
    MakePilot(path, 1, vp);
    ADD_FAILURE() << "accepted speed_factor_min > speed_factor_max";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("speed_factor_min"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "type: operator\nrecovery_align: -1\n";
  EXPECT_THROW(MakePilot(path, 1, vp), InputError);
}

}  // namespace
}  // namespace skystop
