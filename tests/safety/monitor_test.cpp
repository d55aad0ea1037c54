// The monitor against hand-computed C_stop values.
#include "safety/monitor.h"
#include "tests/safety/test_map.h"

#include <gtest/gtest.h>

#include <cmath>

namespace skystop::safety {
namespace {

// The paper's plain always-stop rule (any point ahead, any speed) and no speed envelope: the
// shipped defaults narrow the rule (always_stop_min_proj, _min_speed, _on_path_only) and
// add the envelope; these tests are about the rule itself.
SafetyParams Plain() {
  SafetyParams p;
  p.always_stop_min_proj = 0.0;
  p.always_stop_min_speed = 0.0;
  p.always_stop_on_path_only = false;
  p.envelope_range = 0.0;
  return p;
}

using testing::TestMap;
constexpr double kDeg = M_PI / 180.0;

// A map holding exactly the given points (no snapping), for exact hand computations.
class PointMap : public TestMap {
 public:
  void Add(const Eigen::Vector3d& p) { pts.push_back(p); }
  void OccupiedWithin(const Eigen::Vector3d& c, double r,
                      std::vector<Eigen::Vector3d>* out) const override {
    for (const auto& p : pts)
      if ((p - c).norm() <= r) out->push_back(p);
  }
  std::vector<Eigen::Vector3d> pts;
};

Eigen::Vector3d AtAngle(double dist, double angle) {
  return {dist * std::cos(angle), dist * std::sin(angle), 0.0};
}

TEST(CStop, HandComputedValues) {
  SafetyParams p;
  const Eigen::Vector3d v(2, 0, 0);
  // Head-on at 1 m: 0.6 * 1 - 0.4 * 2 + 0 = -0.2.
  EXPECT_NEAR(CStop(p, {1, 0, 0}, v), -0.2, 1e-12);
  // Oblique, 1.5 m at 30 deg: 0.9 - 0.8 + 1.2 * pi / 6.
  EXPECT_NEAR(CStop(p, AtAngle(1.5, 30 * kDeg), v), 0.1 + 1.2 * M_PI / 6, 1e-12);
  // Perpendicular: proj = 0 is kept: 0.6 - 0.8 + 1.2 * pi / 2.
  EXPECT_NEAR(CStop(p, {0, 1, 0}, v), -0.2 + 0.6 * M_PI, 1e-12);
  // Behind: discarded.
  EXPECT_TRUE(std::isnan(CStop(p, {-1, 0.1, 0}, v)));
  EXPECT_TRUE(std::isnan(CStop(p, {1, 0, 0}, Eigen::Vector3d::Zero())));
}

TEST(Monitor, HeadOnStopsWithTheTriggerDescribed) {
  SafetyParams p;
  PointMap map;
  map.Add({1.0, 0, 1.5});
  Monitor m(p);
  const MonitorResult r = m.Evaluate({0, 0, 1.5}, {2, 0, 0}, map);
  EXPECT_TRUE(r.stop);
  EXPECT_NEAR(r.c_stop_min, -0.2, 1e-12);
  EXPECT_NEAR(r.trigger_distance, 1.0, 1e-12);
  EXPECT_NEAR(r.trigger_angle, 0.0, 1e-6);
  EXPECT_NEAR(r.trigger_c_stop, -0.2, 1e-12);
  EXPECT_EQ(r.evaluated, 1);
}

TEST(Monitor, ObliqueThresholdIsHonoured) {
  SafetyParams p;
  Monitor m(p);
  const Eigen::Vector3d x(0, 0, 1.5);
  // 1.5 m at 10 deg: 0.9 - 0.8 + 1.2 * 0.17453 = 0.3094 > beta: no stop.
  PointMap no;
  no.Add(x + AtAngle(1.5, 10 * kDeg));
  MonitorResult r = m.Evaluate(x, {2, 0, 0}, no);
  EXPECT_FALSE(r.stop);
  EXPECT_NEAR(r.c_stop_min, 0.1 + 1.2 * 10 * kDeg, 1e-12);
  // 1.5 m at 5 deg: 0.2047 < beta: stop.
  PointMap yes;
  yes.Add(x + AtAngle(1.5, 5 * kDeg));
  r = m.Evaluate(x, {2, 0, 0}, yes);
  EXPECT_TRUE(r.stop);
  EXPECT_NEAR(r.trigger_angle, 5 * kDeg, 1e-9);
}

TEST(Monitor, PointsBehindAreDiscarded) {
  SafetyParams p;
  PointMap map;
  map.Add({-0.3, 0, 1.5});  // closer than always_stop_distance, but behind
  map.Add({-1.0, 0.2, 1.5});
  Monitor m(p);
  const MonitorResult r = m.Evaluate({0, 0, 1.5}, {2, 0, 0}, map);
  EXPECT_FALSE(r.stop);
  EXPECT_TRUE(std::isnan(r.c_stop_min));
  EXPECT_EQ(r.evaluated, 0);
}

TEST(Monitor, BelowTheSpeedFloorOnlyTheSweptHullStops) {
  // Below speed_floor C_stop and the always-stop rule say nothing; the hull sweep still runs,
  // so a creep into a point already inside the tube (0.2 m < 0.255 m) stops at 5 mm/s. (It
  // used to return before any rule: creeps under 2 cm/s flew into walls, issue 26.)
  SafetyParams p = Plain();
  PointMap map;
  map.Add({0.2, 0, 1.5});
  const MonitorResult creep = Monitor(p).Evaluate({0, 0, 1.5}, {0.005, 0, 0}, map);
  EXPECT_TRUE(creep.stop);
  EXPECT_TRUE(creep.path_stop);
  EXPECT_FALSE(creep.always_stop);
  EXPECT_TRUE(std::isnan(creep.c_stop_min)) << "no C_stop below the floor";
  EXPECT_FALSE(Monitor(p).Evaluate({0, 0, 1.5}, {0, 0, 0}, map).stop) << "no direction at rest";
  // The same point 0.4 m ahead: outside the tube and the 5.5 mm sweep.
  PointMap far;
  far.Add({0.4, 0, 1.5});
  EXPECT_FALSE(Monitor(p).Evaluate({0, 0, 1.5}, {0.005, 0, 0}, far).stop);
  // Without the sweep nothing stops below the floor, as the paper's monitor.
  p.path_trigger = false;
  EXPECT_FALSE(Monitor(p).Evaluate({0, 0, 1.5}, {0.005, 0, 0}, map).stop);
  // Just above the floor the always-stop distance fires.
  const MonitorResult r = Monitor(p).Evaluate({0, 0, 1.5}, {0.02, 0, 0}, map);
  EXPECT_TRUE(r.stop);
  EXPECT_TRUE(r.always_stop);
}

TEST(Monitor, SlowFlightNearAnObstacleDoesNotStop) {
  // -w2|v|: at 0.1 m/s a point 0.8 m ahead gives 0.48 - 0.04 = 0.44 > beta.
  SafetyParams p;
  PointMap map;
  map.Add({0.8, 0, 1.5});
  Monitor m(p);
  EXPECT_FALSE(m.Evaluate({0, 0, 1.5}, {0.1, 0, 0}, map).stop);
  EXPECT_TRUE(m.Evaluate({0, 0, 1.5}, {1.0, 0, 0}, map).stop);  // 0.48 - 0.4 = 0.08
}

TEST(Monitor, AlwaysStopDistanceAppliesAheadOnly) {
  SafetyParams p = Plain();
  Monitor m(p);
  PointMap side;
  side.Add({0.0, 0.4, 1.5});  // proj = 0: ahead half-space; C_stop = 0.24 - 0.8 + 1.88 > beta
  MonitorResult r = m.Evaluate({0, 0, 1.5}, {2, 0, 0}, side);
  EXPECT_TRUE(r.stop);
  EXPECT_TRUE(r.always_stop);
  EXPECT_NEAR(r.trigger_distance, 0.4, 1e-12);
  PointMap back;
  back.Add({-0.05, 0.4, 1.5});  // slightly behind
  EXPECT_FALSE(m.Evaluate({0, 0, 1.5}, {2, 0, 0}, back).stop);
  // With always_stop_min_proj = -1 it applies in every direction.
  p.always_stop_min_proj = -1.0;
  Monitor all(p);
  EXPECT_TRUE(all.Evaluate({0, 0, 1.5}, {2, 0, 0}, back).stop);
}

TEST(Monitor, AlwaysStopOnPathOnlyIgnoresASurfaceBelowButNotOneAhead) {
  // Hovering 0.3 m over a flat pallet top and flying level at 0.5 m/s: surface points lie
  // within 0.5 m in front (at 37 deg below the motion) but off the swept path.
  SafetyParams p = Plain();
  p.always_stop_min_proj = 0.5;
  p.always_stop_min_speed = 0.3;
  PointMap pallet;
  for (double x = -0.6; x <= 0.61; x += 0.1)
    for (double y = -0.6; y <= 0.61; y += 0.1) pallet.Add({x, y, 1.2});
  const Eigen::Vector3d p_W(0, 0, 1.5), v_W(0.5, 0, 0);
  EXPECT_TRUE(Monitor(p).Evaluate(p_W, v_W, pallet).always_stop) << "the plain rule fires";
  p.always_stop_on_path_only = true;
  const MonitorResult r = Monitor(p).Evaluate(p_W, v_W, pallet);
  EXPECT_FALSE(r.always_stop);
  EXPECT_FALSE(r.stop) << "C_stop itself stays above beta: " << r.c_stop_min;
  // A point on the path within 0.5 m still stops.
  PointMap post = pallet;
  post.Add({0.4, 0.05, 1.5});
  const MonitorResult q = Monitor(p).Evaluate(p_W, v_W, post);
  EXPECT_TRUE(q.always_stop);
  EXPECT_NEAR(q.trigger_distance, std::hypot(0.4, 0.05), 0.06);
}

TEST(Monitor, FloorDoesNotHideATrunkAhead) {
  // Floor cells under a vehicle at 1.5 m and a trunk 1.6 m dead ahead.
  TestMap map(0.1);
  for (double x = -3; x <= 3; x += 0.1)
    for (double y = -3; y <= 3; y += 0.1) map.AddPoint({x, y, 0.05});
  map.AddPoint({1.6, 0.0, 1.5});
  const Eigen::Vector3d x(0.05, 0.05, 1.55);
  const Eigen::Vector3d v(2, 0, 0);
  SafetyParams p;  // k = 0: every point within the trigger bound
  Monitor all(p);
  const MonitorResult r = all.Evaluate(x, v, map);
  EXPECT_TRUE(r.stop);
  EXPECT_NEAR(r.trigger_distance, 1.6, 0.08);
  EXPECT_GT(r.evaluated, 10);
  // The k = 10 nearest reading is fooled by the floor (documents why k = 0 is the default).
  p.k = 10;
  Monitor ten(p);
  EXPECT_FALSE(ten.Evaluate(x, v, map).stop);
}

TEST(Monitor, QueryRadiusIsTheExactTriggerBound) {
  SafetyParams p;
  EXPECT_NEAR(MonitorRadius(p, 2.0), (0.3 + 0.8) / 0.6 + 1e-3, 1e-12);
  EXPECT_NEAR(MonitorRadius(p, 0.0), 0.5 + 1e-3, 1e-12);  // the always-stop distance
  // Without the swept-path trigger, capped by search_radius; with it, never below the
  // stopping distance plus the hull's tube (the cap made fast stops fire late).
  SafetyParams paper = p;
  paper.path_trigger = false;
  EXPECT_NEAR(MonitorRadius(paper, 10.0), 3.0 + 1e-3, 1e-12);
  EXPECT_NEAR(MonitorRadius(p, 10.0),
              StoppingDistance(p, 10.0) + p.vehicle_radius + p.collision_margin + 1e-3, 1e-12);
  EXPECT_GT(MonitorRadius(p, 10.0), 10.0);
  // A point just beyond the bound, dead ahead, has C_stop >= beta.
  const double R = (0.3 + 0.8) / 0.6;
  EXPECT_GE(CStop(p, {R + 1e-6, 0, 0}, {2, 0, 0}), p.beta);
}


// ---- The swept-path trigger ----------------------------------------------------------

// The always-stop rule as assets/safety.yaml sets it (0.3 m/s, 60 deg, on the path only),
// so that these tests see the swept-path trigger and not the prototype's 0.5 m sphere.
SafetyParams Product() { return SafetyParams(); }  // the shipped defaults

TEST(PathTrigger, ASlowGrazeTheAngleTermLetsThroughStops) {
  // 0.2 m/s, a point 0.5 m away 20 deg off the velocity: C_stop = 0.3 - 0.08 + 1.2 * 0.349
  // = 0.64 > beta, but the point is 0.17 m from the velocity line: inside the hull's tube
  // (0.255 m) once the vehicle is within the stopping distance of it.
  SafetyParams p = Product();
  PointMap map;
  map.Add(AtAngle(0.5, 20 * kDeg));
  const Eigen::Vector3d v(0.2, 0, 0);
  EXPECT_GT(CStop(p, AtAngle(0.5, 20 * kDeg), v), p.beta);
  SafetyParams paper = p;
  paper.path_trigger = false;
  EXPECT_FALSE(Monitor(paper).Evaluate({0, 0, 0}, v, map).stop) << "the paper's rule alone";
  // Far from it: the stopping distance at 0.2 m/s is 0.02 + 0.004 + 0.1 m; the tube entry
  // is at along = 0.47 - sqrt(0.255^2 - 0.171^2) = 0.28 m: not yet.
  EXPECT_FALSE(Monitor(p).Evaluate({0, 0, 0}, v, map).stop);
  // 0.2 m closer along the line: the entry is 0.08 m ahead, within H = 0.124 m.
  const MonitorResult r = Monitor(p).Evaluate({0.2, 0, 0}, v, map);
  EXPECT_TRUE(r.stop);
  EXPECT_TRUE(r.path_stop);
  EXPECT_FALSE(r.always_stop);
  EXPECT_NEAR(r.trigger_W.x(), map.pts[0].x(), 1e-12);
}

TEST(PathTrigger, LeavingOrFlyingAlongAWallOneIsNearIsNoApproach) {
  // A wall of points along y = 0.2 (x from -2 to 2, every 0.1 m); the vehicle at the origin
  // is 0.2 m from it, inside the tube.
  SafetyParams p = Product();
  PointMap map;
  for (double x = -2.0; x <= 2.0 + 1e-9; x += 0.1) map.Add({x, 0.2, 0.0});
  Monitor m(p);
  EXPECT_FALSE(m.Evaluate({0, 0, 0}, {0, -0.3, 0}, map).stop) << "straight away";
  EXPECT_FALSE(m.Evaluate({0, 0, 0}, {0.15, -0.26, 0}, map).stop) << "away at 60 deg";
  EXPECT_TRUE(m.Evaluate({0, 0, 0}, {0.3, 0.0, 0}, map).stop) << "along it within the margin";
  EXPECT_TRUE(m.Evaluate({0, 0, 0}, {0.2, 0.05, 0}, map).stop) << "towards it";
  // 0.4 m from the wall, along it: clear of the tube.
  EXPECT_FALSE(m.Evaluate({0, -0.2, 0}, {0.3, 0.0, 0}, map).stop);
}

TEST(PathTrigger, DriftOfACentimetrePerSecondSweepsACentimetre) {
  // The buffer is 1 s of the speed below 0.1 m/s: drift of 1.1 cm/s sweeps 1.2 cm, not 0.1 m.
  // A vehicle 0.3 m from a wall (outside the 0.255 m tube) drifting along it or towards it at
  // that speed is not stopped; one 0.2 m from it (its hull 4.5 cm from the wall) is, whether
  // it drifts along it (as at 5 cm/s) or towards it.
  SafetyParams p = Product();
  PointMap map;
  for (double x = -2.0; x <= 2.0 + 1e-9; x += 0.1) map.Add({x, 0.2, 0.0});
  EXPECT_NEAR(StoppingDistance(p, 0.011), 0.0011 + 0.011 + 0.011 * 0.011 / 10.0, 1e-12);
  EXPECT_FALSE(Monitor(p).Evaluate({0, -0.1, 0}, {0.011, 0.0, 0}, map).stop);
  // (Drift *at* a wall within 0.5 m is C_stop's call: 0.6 |r| < beta at any speed above the
  // floor. The sweep does not fire there.)
  EXPECT_FALSE(Monitor(p).Evaluate({0, -0.1, 0}, {0.0, 0.011, 0}, map).path_stop);
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.011, 0, 0), Eigen::Vector3d(0.05, 0, 0),
                                   Eigen::Vector3d(0, 0.011, 0)}) {
    const MonitorResult r = Monitor(p).Evaluate({0, 0, 0}, v, map);
    EXPECT_TRUE(r.stop) << v.transpose();
    EXPECT_TRUE(r.path_stop) << v.transpose();
  }
  // Straight away from it, slowly: no approach.
  EXPECT_FALSE(Monitor(p).Evaluate({0, 0, 0}, {0.0, -0.011, 0}, map).stop);
}

TEST(PathTrigger, ACreepOfMillimetresASecondMeetsWhatItCreepsInto) {
  // A wall of points at x = 0.25 (a cell grid, y and z every 0.1 m); creeps from 0.5 mm/s to
  // 3 cm/s, head on and at 30 and 60 degrees to its normal, are stopped by the sweep once the
  // wall is inside the tube; 5 cm further back, or parallel to the wall, the sweep is silent.
  SafetyParams p = Product();
  PointMap map;
  for (double y = -1.0; y <= 1.0 + 1e-9; y += 0.1)
    for (double z = -0.5; z <= 0.5 + 1e-9; z += 0.1) map.Add({0.25, y, z});
  for (double v : {0.0005, 0.005, 0.009, 0.015, 0.019, 0.03})
    for (double deg : {0.0, 30.0, 60.0}) {
      const Eigen::Vector3d vel = v * Eigen::Vector3d(std::cos(deg * kDeg), std::sin(deg * kDeg), 0);
      const MonitorResult r = Monitor(p).Evaluate({0, 0, 0}, vel, map);
      EXPECT_TRUE(r.stop && r.path_stop) << v << " m/s at " << deg << " deg";
      // 0.3 m away the sweep does not reach the tube (C_stop may fire above the floor).
      EXPECT_FALSE(Monitor(p).Evaluate({-0.05, 0, 0}, vel, map).path_stop)
          << "0.3 m away, outside the tube and the sweep: " << v << " m/s at " << deg << " deg";
    }
  EXPECT_FALSE(Monitor(p).Evaluate({-0.05, 0, 0}, {0, 0.005, 0}, map).stop) << "parallel, 0.3 m off";
  EXPECT_FALSE(Monitor(p).Evaluate({-0.05, 0, 0}, {0, 0.015, 0}, map).stop) << "parallel, 0.3 m off";
}

TEST(PathTrigger, FastFlightSeesPastTheSearchRadius) {
  // 6 m/s head-on at a point 4.3 m ahead: C_stop = 2.58 - 2.4 = 0.18 < beta, but the 3 m
  // search radius hid it; the swept path covers H(6) + 0.255 = 4.56 m.
  SafetyParams p = Product();
  PointMap map;
  map.Add({4.3, 0, 0});
  SafetyParams paper = p;
  paper.path_trigger = false;
  EXPECT_FALSE(Monitor(paper).Evaluate({0, 0, 0}, {6, 0, 0}, map).stop);
  const MonitorResult r = Monitor(p).Evaluate({0, 0, 0}, {6, 0, 0}, map);
  EXPECT_TRUE(r.stop);
  EXPECT_LT(r.trigger_c_stop, p.beta) << "its C_stop is below beta: it was only out of reach";
}

TEST(PathTrigger, EnvelopeSpeedStopsWithinTheRange) {
  SafetyParams p = Product();
  p.envelope_range = 0.0;
  EXPECT_TRUE(std::isinf(EnvelopeSpeed(p)));  // 0: no envelope
  p.envelope_range = 5.0;
  const double v = EnvelopeSpeed(p);
  EXPECT_NEAR(StoppingDistance(p, v) + p.vehicle_radius + p.collision_margin, 5.0, 1e-9);
  EXPECT_GT(v, 6.0);
  EXPECT_LT(v, 6.5);
}

}  // namespace
}  // namespace skystop::safety
