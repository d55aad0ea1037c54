// Stop trajectories: feasibility over the whole trajectory, thrust, collision against the
// observed map (unknown is unsafe), the boxed-in fallback, the brake baseline.
#include "safety/stop_planner.h"
#include "tests/safety/test_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skystop::safety {
namespace {

using testing::TestMap;

VehicleState Moving(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  VehicleState s;
  s.p_W = p;
  s.v_W = v;
  s.a_W.setZero();
  s.j_W.setZero();
  s.yaw = 0.0;
  s.yaw_rate = 0.0;
  return s;
}

StopTrajectory FromX(const Polynomial::Coefficients& cx, double T) {
  StopTrajectory t;
  t.t0 = 0.0;
  t.duration = T;
  t.yaw_duration = T;
  t.axis[0] = Polynomial(cx);
  return t;
}

TEST(Feasible, CatchesAViolationLateInTheTrajectory) {
  SafetyParams p;
  // x(t) = c t^5: a(t) = 20 c t^3; c = 1 on [0, 1]: a = 0.02 at t = 0.1 (fine for the first
  // tenth), 20 at the end (violates a_max = 10).
  Polynomial::Coefficients c{};
  c[5] = 1.0;
  const StopTrajectory late = FromX(c, 1.0);
  for (int s = 0; s <= 10; ++s) ASSERT_LE(std::abs(late.Derivative(0.01 * s, 2).x()), 0.03);
  EXPECT_FALSE(Feasible(p, late));
  c[5] = 0.4;  // peak 8 m/s^2
  EXPECT_TRUE(Feasible(p, FromX(c, 1.0)));
}

TEST(Feasible, JerkBoundRejectsWhatTheThrustCannotTurnFastEnough) {
  SafetyParams p;
  // x(t) = 2 t^3 on [0, 0.5]: |a| = 12 t <= 6 m/s^2, jerk 12 m/s^3 all along.
  Polynomial::Coefficients c{};
  c[3] = 2.0;
  const StopTrajectory gentle = FromX(c, 0.5);
  c[3] = 1.0;
  c[4] = -2.0;  // x = t^3 - 2 t^4: |a| = |6 t - 24 t^2| <= 3, jerk 6 - 48 t: -18 m/s^3 at the end
  const StopTrajectory twisting = FromX(c, 0.5);
  EXPECT_TRUE(Feasible(p, gentle));  // j_max 0: no bound
  EXPECT_TRUE(Feasible(p, twisting));
  p.j_max = 15.0;
  EXPECT_TRUE(Feasible(p, gentle));
  EXPECT_FALSE(Feasible(p, twisting));
}

TEST(Feasible, BoundsTheNormNotEachAxis) {
  SafetyParams p;
  StopTrajectory t;
  t.duration = 1.0;
  Polynomial::Coefficients c{};
  c[2] = 0.5 * 8.0;  // 8 m/s^2 on x and on y: each below 10, the norm 11.3 above
  t.axis[0] = Polynomial(c);
  t.axis[1] = Polynomial(c);
  EXPECT_FALSE(Feasible(p, t));
}

TEST(Feasible, ThrustLimit) {
  SafetyParams p;
  StopTrajectory up;
  up.duration = 1.0;
  Polynomial::Coefficients c{};
  c[2] = 0.5 * 9.0;  // a_z = +9: |a| fine, thrust 18.81
  up.axis[2] = Polynomial(c);
  EXPECT_TRUE(Feasible(p, up));  // default limit 22.07
  p.max_thrust_accel = 15.0;
  EXPECT_FALSE(Feasible(p, up));
  StopTrajectory down = up;
  c[2] = -0.5 * 7.0;  // a_z = -7: thrust 2.81 m/s^2, above the controller's floor
  down.axis[2] = Polynomial(c);
  EXPECT_TRUE(Feasible(p, down));
  c[2] = -0.5 * 9.0;  // a_z = -9: thrust 0.81 m/s^2, below the 0.2 g floor: cannot be flown
  down.axis[2] = Polynomial(c);
  EXPECT_FALSE(Feasible(p, down));
}

TEST(Feasible, TiltLimit) {
  // 9 m/s^2 sideways while descending at 6 m/s^2: |a| 10.8 > a_max; 8 sideways and 5 down:
  // |a| 9.4 fine, thrust (8, 0, 4.81) is 59 deg from vertical > the 55 deg limit.
  SafetyParams p;
  StopTrajectory t;
  t.duration = 1.0;
  Polynomial::Coefficients cx{}, cz{};
  cx[2] = 0.5 * 8.0;
  cz[2] = -0.5 * 5.0;
  t.axis[0] = Polynomial(cx);
  t.axis[2] = Polynomial(cz);
  EXPECT_FALSE(Feasible(p, t));
  EXPECT_FALSE(ThrustFeasible(p, {8.0, 0.0, -5.0}));
  EXPECT_TRUE(ThrustFeasible(p, {8.0, 0.0, -2.0}));  // 51 deg
  p.max_tilt = 1.2;  // 69 deg
  EXPECT_TRUE(Feasible(p, t));
}

TEST(CollisionFree, UnknownSpaceOnThePathRejects) {
  SafetyParams p;
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {10, 10, 5});
  StopPlanner planner(p);
  const VehicleState s = Moving({0, 0, 1.5}, {2, 0, 0});
  StopTrajectory t;
  double peak = 0;
  ASSERT_TRUE(planner.Solve(0.0, s, {1.2, 0, 1.5}, &t, &peak));
  planner.Gather(s, map);
  EXPECT_TRUE(planner.CollisionFree(t, map, peak));
  // A small unobserved pocket on the path.
  map.AddUnknown({0.6, -0.05, 1.45}, {0.7, 0.05, 1.55});
  planner.Gather(s, map);
  EXPECT_FALSE(planner.CollisionFree(t, map, peak));
}

TEST(CollisionFree, ClearanceIsVehicleRadiusPlusMargin) {
  SafetyParams p;
  StopPlanner planner(p);
  const VehicleState s = Moving({0.05, 0.05, 1.55}, {2, 0, 0});
  StopTrajectory t;
  double peak = 0;
  ASSERT_TRUE(planner.Solve(0.0, s, {1.25, 0.05, 1.55}, &t, &peak));
  for (double y : {0.35, 0.25}) {  // centre 0.30 / 0.20 off the path; inset 0.255
    TestMap map(0.1);
    map.AddFree({-10, -10, 0}, {10, 10, 5});
    map.AddPoint({0.65, y, 1.55});
    planner.Gather(s, map);
    EXPECT_EQ(planner.CollisionFree(t, map, peak), y > 0.3) << y;
  }
}

TEST(Plan, OpenSpaceEscapesToRestAtAGridPoint) {
  SafetyParams p;
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {10, 10, 5});
  map.AddBox({2.0, -1, 0}, {2.2, 1, 3});  // a wall ahead
  StopPlanner planner(p);
  VehicleState s = Moving({0, 0, 1.5}, {2, 0.2, 0});
  s.a_W = {1.0, 0.5, -0.3};
  s.j_W = {3.0, 0.0, 2.0};
  StopTrajectory t;
  ASSERT_TRUE(planner.Plan(1.0, s, map, 7, &t));
  EXPECT_GE(planner.candidates_tried(), 1);
  int accepted = 0;
  for (size_t c = 0; c < planner.verdicts().size(); ++c) {
    if (planner.verdicts()[c] == kAccepted) {
      ++accepted;
      EXPECT_EQ(static_cast<int>(c) + 1, planner.candidates_tried());
      EXPECT_LT((t.EndPosition() - planner.grid()[planner.samples()[c]]).norm(), 1e-9);
    }
  }
  EXPECT_EQ(accepted, 1);
  // Starts at the state, ends at rest.
  const TrackingReference r0 = t.At(1.0);
  EXPECT_LT((r0.p_W - s.p_W).norm(), 1e-9);
  EXPECT_LT((r0.v_W - s.v_W).norm(), 1e-9);
  EXPECT_LT((r0.a_W - s.a_W).norm(), 1e-9);
  // From zero jerk by default (plan_from_jerk: the estimate is a noisy double difference)...
  EXPECT_LT(r0.j_W.norm(), 1e-9);
  {
    // ...or from the estimated jerk, the paper's boundary condition.
    SafetyParams pj = p;
    pj.plan_from_jerk = true;
    StopPlanner pjp(pj);
    StopTrajectory tj;
    ASSERT_TRUE(pjp.Plan(1.0, s, map, 7, &tj));
    EXPECT_LT((tj.At(1.0).j_W - s.j_W).norm(), 1e-9);
  }
  EXPECT_LT(t.Derivative(t.duration, 1).norm(), 1e-9);
  EXPECT_LT(t.Derivative(t.duration, 2).norm(), 1e-9);
  // Clear of the wall all along.
  for (double tau = 0; tau <= t.duration; tau += 0.01) {
    EXPECT_GE(map.Clearance(t.Position(tau), 10), p.vehicle_radius + p.collision_margin);
  }
  // Deterministic.
  StopPlanner again(p);
  StopTrajectory t2;
  again.Plan(1.0, s, map, 7, &t2);
  EXPECT_EQ(t.EndPosition(), t2.EndPosition());
  EXPECT_EQ(t.duration, t2.duration);
}

TEST(Plan, BoxedInFallsBack) {
  SafetyParams p;
  TestMap map(0.1);
  // Fast, and a wall 0.8 m ahead: no stop can end in front of it.
  map.AddFree({-10, -10, 0}, {0.85, 10, 5});
  map.AddBox({0.9, -3, 0.5}, {1.0, 3, 2.5});
  StopPlanner planner(p);
  const VehicleState s = Moving({0.05, 0.05, 1.55}, {4, 0, 0});
  StopTrajectory t;
  EXPECT_FALSE(planner.Plan(0.0, s, map, 1, &t));
  ASSERT_GT(planner.samples().size(), 0u);
  EXPECT_EQ(planner.candidates_tried(), static_cast<int>(planner.samples().size()));
  for (int v : planner.verdicts()) EXPECT_TRUE(v == kInfeasible || v == kCollides);
  // The fallback is a goal-free rest-to-rest stop that is dynamically feasible.
  EXPECT_TRUE(Feasible(p, t));
  EXPECT_LT(t.Derivative(t.duration, 1).norm(), 1e-9);
  EXPECT_GT(t.EndPosition().x(), s.p_W.x());  // it stops ahead, along its velocity
}

TEST(PlanProfile, TimesEachPhaseWithoutChangingThePlan) {
  SafetyParams p;
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {0.85, 10, 5});
  map.AddBox({0.9, -3, 0.5}, {1.0, 3, 2.5});  // boxed in: every phase runs, the fallback too
  map.AddFree({-10, -10, 0}, {10, 10, 5});
  const VehicleState boxed = Moving({0.05, 0.05, 1.55}, {4, 0, 0});
  const VehicleState open = Moving({-5, 0, 1.5}, {2, 0.2, 0});
  for (const VehicleState& s : {boxed, open}) {
    StopPlanner plain(p), timed(p);
    PlanProfile prof;
    timed.SetProfile(&prof);
    StopTrajectory a, b;
    const bool ea = plain.Plan(1.0, s, map, 7, &a), eb = timed.Plan(1.0, s, map, 7, &b);
    EXPECT_EQ(ea, eb);
    EXPECT_EQ(a.EndPosition(), b.EndPosition());
    EXPECT_EQ(a.duration, b.duration);
    EXPECT_EQ(plain.candidates_tried(), timed.candidates_tried());
    EXPECT_EQ(prof.plans, 1);
    EXPECT_EQ(prof.candidates, timed.candidates_tried());
    EXPECT_EQ(prof.fallbacks, eb ? 0 : 1);
    EXPECT_EQ(prof.points, static_cast<long>(timed.obstacles().points().size()));
    EXPECT_GT(prof.gather, 0.0);
    EXPECT_GT(prof.grid, 0.0);
    EXPECT_GT(prof.solve, 0.0);
    EXPECT_EQ(prof.fallback > 0.0, !eb);
    EXPECT_NEAR(prof.Total(), prof.gather + prof.grid + prof.sampling + prof.solve + prof.collision + prof.fallback, 1e-12);
  }
}

TEST(Plan, AllUnknownAheadFallsBack) {
  SafetyParams p;
  TestMap map(0.1);  // nothing observed free at all
  StopPlanner planner(p);
  StopTrajectory t;
  EXPECT_FALSE(planner.Plan(0.0, Moving({0, 0, 1.5}, {2, 0, 0}), map, 1, &t));
  EXPECT_TRUE(planner.grid().empty());
}

TEST(Brake, StopsStraightAtMaximumDeceleration) {
  SafetyParams p;
  StopPlanner planner(p);
  VehicleState s = Moving({1, 2, 1.5}, {2, -1, 0.5});
  const StopTrajectory t = planner.Brake(3.0, s);
  const Eigen::Vector3d u = s.v_W.normalized();
  EXPECT_NEAR(t.duration, s.v_W.norm() / p.a_max, 1e-12);
  for (double tau = 0; tau <= t.duration; tau += t.duration / 20) {
    const Eigen::Vector3d r = t.Position(tau) - s.p_W;
    EXPECT_LT((r - r.dot(u) * u).norm(), 1e-12);  // on the velocity line
    EXPECT_NEAR(t.Derivative(tau, 2).norm(), p.a_max, 1e-9);
  }
  const TrackingReference end = t.At(3.0 + t.duration + 0.1);
  EXPECT_LT(end.v_W.norm(), 1e-12);
  EXPECT_NEAR((end.p_W - s.p_W).norm(), s.v_W.squaredNorm() / (2 * p.a_max), 1e-9);
}


TEST(ClosePlan, AStopIssuedWithinTheMarginStillFindsAnEscapeThatGetsNoCloser) {
  // A wall of cells at x = 1.05 (faces at 1.0); the vehicle at x = 0.81, 0.245 m from the
  // cell centres (inside the 0.255 m margin), sliding towards it at 0.25 m/s, 7 deg.
  SafetyParams p;
  TestMap map(0.1);
  map.AddFree({-5, -5, 0}, {0.999, 5, 5});
  map.AddBox({1.0, -3.0, 0.0}, {1.1, 3.0, 3.0});
  StopPlanner planner(p);
  const VehicleState s = Moving({0.81, 0.0, 1.5}, {0.25 * std::sin(0.122), 0.25 * std::cos(0.122), 0});
  StopTrajectory t;
  const bool escaped = planner.Plan(0.0, s, map, 7, &t);
  int infeasible = 0, collides = 0;
  for (int v : planner.verdicts()) (v == kInfeasible ? infeasible : collides) += v >= 2;
  ASSERT_TRUE(escaped) << "every candidate was rejected: " << planner.grid().size() << " grid, "
                       << infeasible << " infeasible, " << collides << " collide";
  const double c0 = map.Clearance(s.p_W, 10);
  ASSERT_LT(c0, p.vehicle_radius + p.collision_margin);
  EXPECT_LT(planner.required_clearance(), c0);
  EXPECT_GT(planner.required_clearance(), c0 - 0.03);
  // Just outside the margin the same holds (the rule is continuous at the margin).
  for (double tau = 0; tau <= t.duration; tau += 0.01)
    EXPECT_GE(map.Clearance(t.Position(tau), 10), planner.required_clearance() - 1e-9)
        << "at tau " << tau;
  EXPECT_GE(map.Clearance(t.EndPosition(), 10), p.vehicle_radius + p.collision_margin);
}

TEST(ClosePlan, TheFallbackTakesTheCollisionFreeBrakeOverAFreeEndThatCollides) {
  // 6 m/s at a wall 3 m ahead, escapes unreachable (a grid of one point): the free-end
  // ladder's feasible stops run 2.6 m and more, into the wall's margin; the brake at 10 m/s^2
  // stops in 1.8 m. The fallback must fly a stop the map says is clear.
  SafetyParams p;
  p.grid_extent_max = 0.01;
  TestMap map(0.1);
  map.AddFree({-5, -5, 0}, {2.999, 5, 5});
  map.AddBox({3.0, -3.0, 0.0}, {3.1, 3.0, 3.0});
  StopPlanner planner(p);
  const VehicleState s = Moving({0.0, 0.0, 1.5}, {6.0, 0.0, 0.0});
  StopTrajectory t;
  EXPECT_FALSE(planner.Plan(0.0, s, map, 7, &t));  // no escape: the fallback
  double least = 1e9;
  for (double tau = 0; tau <= t.duration; tau += 0.005)
    least = std::min(least, map.Clearance(t.Position(tau), 10));
  EXPECT_GE(least, p.vehicle_radius + p.collision_margin);
  EXPECT_LT(t.EndPosition().x(), 3.0 - p.vehicle_radius - p.collision_margin);
}

TEST(Brake, RespectsTheTiltLimitWhileDescending) {
  // Descending steeply: a straight brake at a_max would tilt the thrust past the limit.
  SafetyParams p;
  StopPlanner planner(p);
  const VehicleState s = Moving({0, 0, 3}, {3.0, 0.0, -3.0});
  const StopTrajectory t = planner.Brake(0.0, s);
  for (double tau = 0; tau < t.duration; tau += 0.01)
    EXPECT_TRUE(ThrustFeasible(p, t.Derivative(tau, 2))) << "at tau " << tau;
}

}  // namespace
}  // namespace skystop::safety
