// The supervisor's state machine flying a simple simulated vehicle: tracking mode follows
// the reference exactly, velocity mode is a first-order lag towards the command.
#include "safety/supervisor.h"
#include "tests/safety/test_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skystop::safety {
namespace {

using testing::TestMap;
constexpr double kDt = 1.0 / 250.0;

// A wall across +x at x in [4.0, 4.2], observed: free space up to it.
TestMap WallMap() {
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {3.99, 10, 5});
  map.AddBox({4.0, -2.0, 0.5}, {4.2, 2.0, 2.5});
  return map;
}

struct Sim {
  VehicleState s;
  double t = 0.0;
  SupervisorOutput last;
  Sim() {
    s.p_W = {0.05, 0.05, 1.55};
    s.v_W.setZero();
    s.a_W.setZero();
    s.j_W.setZero();
    s.yaw = 0.0;
    s.yaw_rate = 0.0;
  }
  // One control step; returns the output the vehicle flew.
  const SupervisorOutput& Step(Supervisor& sup, const VelocityCommand& cmd, const MapQuery& m) {
    last = sup.Step(t, s, cmd, m);
    if (last.track) {
      const Eigen::Vector3d v_prev = s.v_W;
      s.p_W = last.reference.p_W;
      s.v_W = last.reference.v_W;
      s.a_W = last.reference.a_W;
      s.j_W = last.reference.j_W;
      (void)v_prev;
      s.yaw = last.reference.yaw;
      s.yaw_rate = last.reference.yaw_rate;
    } else {
      const Eigen::Vector3d a = (last.velocity.v_W - s.v_W) / 0.3;  // 0.3 s lag
      s.j_W = (a - s.a_W) / kDt;
      s.a_W = a;
      s.v_W += a * kDt;
      s.p_W += s.v_W * kDt;
      s.yaw_rate = last.velocity.yaw_rate;
      s.yaw += s.yaw_rate * kDt;
    }
    t += kDt;
    return last;
  }
  // Flies `seconds`; returns the least clearance seen.
  double Fly(Supervisor& sup, const VelocityCommand& cmd, const TestMap& m, double seconds) {
    double least = 1e9;
    for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) {
      Step(sup, cmd, m);
      least = std::min(least, m.Clearance(s.p_W, 10.0));
    }
    return least;
  }
};

VelocityCommand Forward(double v) {
  VelocityCommand c;
  c.v_W = {v, 0, 0};
  return c;
}

TEST(Supervisor, StopsBeforeAWallAndEndsAtRestAtTheEscapePoint) {
  const TestMap map = WallMap();
  SafetyParams p;
  Supervisor sup(Method::kOn, p);
  Sim sim;
  int stops = 0;
  for (int i = 0; i < 2000 && stops == 0; ++i) {
    if (sim.Step(sup, Forward(2.0), map).stop_issued) ++stops;
  }
  ASSERT_EQ(stops, 1);
  EXPECT_EQ(sup.state(), SupervisorState::kStopping);
  const StopRecord& rec = sup.LastStop();
  EXPECT_EQ(rec.kind, "escape");
  EXPECT_GT(rec.speed_mps, 1.5);
  EXPECT_LT(rec.c_stop, p.beta);
  EXPECT_NEAR(rec.obstacle_distance_m, (rec.trigger_W - rec.p_W).norm(), 1e-9);
  EXPECT_GE(rec.candidates_tried, 1);
  // The accepted candidate is the end of the executed path.
  const Diagnostics& d = sup.diagnostics();
  Eigen::Vector3d escape = Eigen::Vector3d::Constant(kNaN);
  for (size_t c = 0; c < d.sampled_verdict.size(); ++c)
    if (d.sampled_verdict[c] == 1) escape = d.sampled_W[c];
  ASSERT_TRUE(escape.allFinite());
  ASSERT_FALSE(d.stop_path_W.empty());
  EXPECT_LT((d.stop_path_W.back() - escape).norm(), 1e-9);
  // Fly the stop out (the pilot keeps pushing: ignored).
  double least = 1e9;
  while (sup.state() == SupervisorState::kStopping) {
    sim.Step(sup, Forward(2.0), map);
    least = std::min(least, map.Clearance(sim.s.p_W, 10.0));
  }
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  EXPECT_LT((sim.s.p_W - escape).norm(), 1e-9);
  EXPECT_LT(sim.s.v_W.norm(), 1e-9);
  EXPECT_GE(least, p.vehicle_radius + p.collision_margin);
}

TEST(Supervisor, APilotPushingIntoTheWallIsHeldForever) {
  const TestMap map = WallMap();
  SafetyParams p;
  Supervisor sup(Method::kOn, p);
  Sim sim;
  const double least = sim.Fly(sup, Forward(2.0), map, 20.0);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  EXPECT_GE(least, p.vehicle_radius + p.collision_margin);
  EXPECT_TRUE(sim.last.track);
  EXPECT_LT(sim.s.v_W.norm(), 1e-9);
}

TEST(Supervisor, NeutralThenIntoTheWallKeepsHolding) {
  const TestMap map = WallMap();
  Supervisor sup(Method::kOn, SafetyParams());
  Sim sim;
  sim.Fly(sup, Forward(2.0), map, 4.0);
  ASSERT_EQ(sup.state(), SupervisorState::kHolding);
  const Eigen::Vector3d held = sim.s.p_W;
  sim.Fly(sup, Forward(0.0), map, 0.5);
  sim.Fly(sup, Forward(1.5), map, 3.0);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  EXPECT_LT((sim.s.p_W - held).norm(), 1e-9);
}

TEST(Supervisor, NeutralThenASafeDirectionHandsBack) {
  const TestMap map = WallMap();
  Supervisor sup(Method::kOn, SafetyParams());
  Sim sim;
  sim.Fly(sup, Forward(2.0), map, 4.0);
  ASSERT_EQ(sup.state(), SupervisorState::kHolding);
  // Pushing away without passing neutral first: still held.
  sim.Fly(sup, Forward(-1.0), map, 0.5);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  sim.Fly(sup, Forward(0.0), map, 0.2);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  sim.Step(sup, Forward(-1.0), map);
  EXPECT_EQ(sup.state(), SupervisorState::kMonitoring);
  EXPECT_FALSE(sim.last.track);
  EXPECT_EQ(sim.last.velocity.v_W, Eigen::Vector3d(-1.0, 0, 0));
  // And it flies away unhindered.
  const double x0 = sim.s.p_W.x();
  sim.Fly(sup, Forward(-1.0), map, 2.0);
  EXPECT_EQ(sup.state(), SupervisorState::kMonitoring);
  EXPECT_LT(sim.s.p_W.x(), x0 - 1.0);
}

TEST(Supervisor, InPlaceYawPassesWhileHolding) {
  const TestMap map = WallMap();
  Supervisor sup(Method::kOn, SafetyParams());
  Sim sim;
  sim.Fly(sup, Forward(2.0), map, 4.0);
  ASSERT_EQ(sup.state(), SupervisorState::kHolding);
  const Eigen::Vector3d held = sim.s.p_W;
  const double yaw0 = sim.s.yaw;
  VelocityCommand yaw;
  yaw.yaw_rate = 0.5;
  sim.Fly(sup, yaw, map, 2.0);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  EXPECT_NEAR(sim.s.yaw - yaw0, 0.5 * 2.0, 0.5 * 2 * kDt + 1e-9);
  EXPECT_DOUBLE_EQ(sim.last.reference.yaw_rate, 0.5);
  EXPECT_LT((sim.s.p_W - held).norm(), 1e-9);
}

TEST(Supervisor, OffNeverStopsButReportsCStop) {
  const TestMap map = WallMap();
  Supervisor sup(Method::kOff, SafetyParams());
  Sim sim;
  bool saw_low = false;
  for (int i = 0; i < 500; ++i) {
    const SupervisorOutput& o = sim.Step(sup, Forward(2.0), map);
    EXPECT_FALSE(o.track);
    EXPECT_FALSE(o.stop_issued);
    const double c = sup.diagnostics().c_stop_min;
    saw_low = saw_low || (std::isfinite(c) && c < 0.3);
  }
  EXPECT_TRUE(saw_low);
  EXPECT_EQ(sup.stops_issued(), 0);
}

TEST(Supervisor, BrakeStopsStraightAndHolds) {
  const TestMap map = WallMap();
  SafetyParams p;
  Supervisor sup(Method::kBrake, p);
  Sim sim;
  VelocityCommand cmd;
  cmd.v_W = {2.0, 0.3, 0.0};
  bool issued = false;
  for (int i = 0; i < 2000 && !issued; ++i) issued = sim.Step(sup, cmd, map).stop_issued;
  ASSERT_TRUE(issued);
  EXPECT_EQ(sup.LastStop().kind, "fallback");
  EXPECT_EQ(sup.LastStop().candidates_tried, 0);
  const Eigen::Vector3d p0 = sup.LastStop().p_W;
  const Eigen::Vector3d u = (sup.diagnostics().stop_path_W.back() - p0).normalized();
  for (const auto& q : sup.diagnostics().stop_path_W) {
    const Eigen::Vector3d r = q - p0;
    EXPECT_LT((r - r.dot(u) * u).norm(), 1e-9);
  }
  const double least = sim.Fly(sup, cmd, map, 5.0);
  EXPECT_EQ(sup.state(), SupervisorState::kHolding);
  EXPECT_GT(least, p.vehicle_radius);
}

TEST(Supervisor, SameInputsSameOutputs) {
  const TestMap map = WallMap();
  Supervisor a(Method::kOn, SafetyParams()), b(Method::kOn, SafetyParams());
  Sim sa, sb;
  for (int i = 0; i < 1500; ++i) {
    sa.Step(a, Forward(2.0), map);
    sb.Step(b, Forward(2.0), map);
    ASSERT_EQ(sa.s.p_W, sb.s.p_W);
  }
}

TEST(Supervisor, EscapePointsRespectBounds) {
  const TestMap map = WallMap();
  SafetyParams p;
  Supervisor sup(Method::kOn, p);
  sup.SetBounds({-10, -10, 0}, {10, 10, 1.8});
  Sim sim;
  sim.Fly(sup, Forward(2.0), map, 3.0);
  ASSERT_GE(sup.stops_issued(), 1);
  for (const auto& e : sup.diagnostics().grid_W) {
    EXPECT_LE(e.z(), 1.8 - p.vehicle_radius - p.collision_margin + 1e-12);
  }
}

TEST(ToString, NamesTheStates) {
  EXPECT_STREQ(ToString(SupervisorState::kMonitoring), "monitoring");
  EXPECT_STREQ(ToString(SupervisorState::kStopping), "stopping");
  EXPECT_STREQ(ToString(SupervisorState::kHolding), "holding");
}


TEST(Supervisor, AfterAStopACreepTowardsTheWallIsRefusedAndAwayIsHandedBack) {
  // The hand-back sweeps the commanded motion (stopping distance + 0.5 s of it): a creep
  // at 0.15 m/s that C_stop and the always-stop rule let through is refused.
  TestMap map = WallMap();
  SafetyParams p;
  Supervisor sup(Method::kOn, p);
  Sim sim;
  sim.Fly(sup, Forward(2.0), map, 4.0);
  ASSERT_EQ(sup.stops_issued(), 1);
  ASSERT_EQ(sup.state(), SupervisorState::kHolding);
  sim.Fly(sup, Forward(0.0), map, 0.5);  // sticks neutral
  // A creep at the wall, below the always-stop rule's 0.3 m/s and with C_stop above beta
  // all the way in: refused at the hold point, or handed back and stopped again.
  const double creep = 0.15;
  const double least = sim.Fly(sup, Forward(creep), map, 20.0);
  EXPECT_GT(least, p.vehicle_radius) << "the creep reached the wall";
  EXPECT_NE(sup.state(), SupervisorState::kMonitoring) << "held or stopped again";
  // Away from the wall: handed back at once.
  sim.Fly(sup, Forward(0.0), map, 0.2);
  sim.Step(sup, Forward(-0.5), map);
  EXPECT_EQ(sup.state(), SupervisorState::kMonitoring);
}

}  // namespace
}  // namespace skystop::safety
