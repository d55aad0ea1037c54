// The PX4-style limiter baseline.
#include "safety/limiter.h"
#include "safety/supervisor.h"
#include "tests/safety/test_map.h"

#include <gtest/gtest.h>

namespace skystop::safety {
namespace {

using testing::TestMap;

TestMap WallAhead(double x) {
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {x - 0.01, 10, 5});
  map.AddBox({x, -2.0, 0.5}, {x + 0.2, 2.0, 2.5});
  return map;
}

TEST(MaxSpeedFromDistance, MatchesAJerkLimitedStop) {
  // PX4's model: from v the stop covers v^2 / (2A) + 2 v A / J; check the inverse.
  const double A = 5, J = 20;
  for (double v : {0.5, 1.0, 2.0, 4.0}) {
    const double d = v * v / (2 * A) + 2 * v * A / J;
    EXPECT_NEAR(MaxSpeedFromDistance(A, J, d), v, 1e-9);
  }
  EXPECT_EQ(MaxSpeedFromDistance(A, J, -0.1), 0.0);
}

TEST(Limiter, LimitsTowardsAnObstacleNotAwayOrAlong) {
  SafetyParams p;
  const TestMap map = WallAhead(1.5);
  VelocityLimiter lim(p);
  const Eigen::Vector3d x(0.05, 0.05, 1.55), v = Eigen::Vector3d::Zero();
  VelocityCommand cmd;
  cmd.v_W = {2.0, 0, 0};
  const VelocityCommand towards = lim.Limit(x, v, cmd, map);
  EXPECT_LT(towards.v_W.x(), 2.0);
  EXPECT_GE(towards.v_W.x(), 0.0);
  const double d = map.Clearance(x, 10.0) - (p.vehicle_radius + p.collision_margin + 0.3);
  EXPECT_NEAR(towards.v_W.x(), MaxSpeedFromDistance(5, 20, d), 0.05);
  cmd.v_W = {-2.0, 0, 0};
  EXPECT_EQ(lim.Limit(x, v, cmd, map).v_W, cmd.v_W);  // away: untouched
  cmd.v_W = {0, 0, 0.5};
  EXPECT_NEAR((lim.Limit(x, v, cmd, map).v_W - cmd.v_W).norm(), 0.0, 1e-12);  // up: untouched
  cmd.yaw_rate = 0.3;
  EXPECT_EQ(lim.Limit(x, v, cmd, map).yaw_rate, 0.3);
}

TEST(Limiter, NeverStopsAndNeverHitsTheWall) {
  SafetyParams p;
  const TestMap map = WallAhead(3.0);
  Supervisor sup(Method::kLimiter, p);
  VehicleState s;
  s.p_W = {0.05, 0.05, 1.55};
  s.v_W.setZero();
  s.a_W.setZero();
  s.j_W.setZero();
  s.yaw = s.yaw_rate = 0.0;
  VelocityCommand cmd;
  cmd.v_W = {2.5, 0, 0};
  const double dt = 1.0 / 250;
  for (int i = 0; i < 2500; ++i) {
    const SupervisorOutput o = sup.Step(i * dt, s, cmd, map);
    ASSERT_FALSE(o.track);
    ASSERT_FALSE(o.stop_issued);
    const Eigen::Vector3d a = (o.velocity.v_W - s.v_W) / 0.2;
    s.a_W = a;
    s.v_W += a * dt;
    s.p_W += s.v_W * dt;
  }
  EXPECT_EQ(sup.state(), SupervisorState::kMonitoring);
  EXPECT_EQ(sup.stops_issued(), 0);
  EXPECT_LT(s.p_W.x(), 3.0 - p.vehicle_radius - p.collision_margin);
  EXPECT_GT(s.p_W.x(), 1.5);  // it did get reasonably close
}

TEST(Limiter, FloorBelowLimitsOnlyDescent) {
  SafetyParams p;
  TestMap map(0.1);
  for (double x = -3; x <= 3; x += 0.1)
    for (double y = -3; y <= 3; y += 0.1) map.AddPoint({x, y, 0.05});
  VelocityLimiter lim(p);
  VelocityCommand cmd;
  cmd.v_W = {2.0, 0, -1.0};
  const VelocityCommand out = lim.Limit({0.05, 0.05, 0.9}, Eigen::Vector3d::Zero(), cmd, map);
  EXPECT_DOUBLE_EQ(out.v_W.x(), 2.0);
  EXPECT_GT(out.v_W.z(), -1.0);
}

}  // namespace
}  // namespace skystop::safety
