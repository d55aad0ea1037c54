// The flight core against what a pilot notices: hover holds, velocity steps settle without
// much overshoot, the yaw rate is what was commanded, free fall is g, tracking follows a
// smooth stop, and contact with an obstacle is registered when and where the hull meets it.
// Real Bullet physics, the real controller and rotor model; no sensing, no safety.
#include "engine/pilots.h"
#include "tests/engine/test_util.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace skystop {
namespace {

using testing::FlightSim;
using testing::OpenWorld;
using testing::ShippedVehicle;

constexpr double kG = 9.81;
constexpr double kDeg = M_PI / 180.0;

safety::VelocityCommand Cmd(const Eigen::Vector3d& v_W, double yaw_rate = 0.0) {
  safety::VelocityCommand c;
  c.v_W = v_W;
  c.yaw_rate = yaw_rate;
  return c;
}

// ---------------------------------------------------------------- hover

TEST(Hover, HoldsPositionWithinThreeCentimetresForTenSeconds) {
  const VehicleParams vp = ShippedVehicle();
  for (const double yaw : {0.0, 1.1, -2.5}) {
    SCOPED_TRACE("start yaw " + std::to_string(yaw));
    const Eigen::Vector3d p0(1.0, -2.0, 5.0);
    FlightSim sim(vp, OpenWorld(), p0, yaw);
    double worst = 0.0, worst_yaw = 0.0;
    while (sim.t() < 10.0) {
      sim.Velocity(Cmd(Eigen::Vector3d::Zero()));
      worst = std::max(worst, (sim.body().p_W - p0).norm());
      worst_yaw = std::max(worst_yaw, std::fabs(std::remainder(sim.yaw() - yaw, 2 * M_PI)));
    }
    EXPECT_LT(worst, 0.03) << "hover drifted";
    EXPECT_LT(worst_yaw, 1.0 * kDeg) << "hover heading drifted";
    EXPECT_LT(sim.body().v_W.norm(), 0.01);
  }
}

// ---------------------------------------------------------------- velocity steps

struct StepResponse {
  double peak = 0.0;          ///< max of v . u (m/s)
  double t95 = -1.0;          ///< first time v . u >= 0.95 target (s); -1 never
  double final_error = 0.0;   ///< |v - v_cmd| at the end (m/s)
};

// Steps the commanded velocity from rest to `v_cmd_W` and records the response along it.
StepResponse FlyStep(const VehicleParams& vp, double yaw, const Eigen::Vector3d& v_cmd_W,
                     double duration) {
  FlightSim sim(vp, OpenWorld(), Eigen::Vector3d(0, 0, 20), yaw);
  const double target = v_cmd_W.norm();
  const Eigen::Vector3d u = v_cmd_W / target;
  StepResponse r;
  while (sim.t() < duration) {
    sim.Velocity(Cmd(v_cmd_W));
    const double s = sim.body().v_W.dot(u);
    r.peak = std::max(r.peak, s);
    if (r.t95 < 0 && s >= 0.95 * target) r.t95 = sim.t();
  }
  r.final_error = (sim.body().v_W - v_cmd_W).norm();
  return r;
}

TEST(VelocityStep, ForwardAndSidewaysSettleWithBoundedOvershootAtAnyHeading) {
  const VehicleParams vp = ShippedVehicle();
  // The heading frame: forward along the yaw, left 90 degrees to it (pilots.h ToWorld).
  for (const double yaw : {0.0, 0.6, 2.0, -2.8}) {
    for (const StickCommand stick : {StickCommand{2.0, 0, 0, 0}, StickCommand{0, 2.0, 0, 0},
                                     StickCommand{-2.0, 0, 0, 0}}) {
      SCOPED_TRACE("yaw " + std::to_string(yaw) + " forward " + std::to_string(stick.forward) +
                   " left " + std::to_string(stick.left));
      const Eigen::Vector3d v_cmd = ToWorld(stick, yaw).v_W;
      const StepResponse r = FlyStep(vp, yaw, v_cmd, 4.0);
      EXPECT_LT(r.peak, 1.15 * 2.0) << "overshoot above 15 %";
      ASSERT_GE(r.t95, 0.0) << "never reached 95 % of the command";
      EXPECT_LE(r.t95, 2.0) << "too slow to reach 95 %";
      EXPECT_LT(r.final_error, 0.05) << "did not settle on the command";
    }
  }
}

TEST(VelocityStep, VerticalStepsSettleWithBoundedOvershoot) {
  const VehicleParams vp = ShippedVehicle();
  for (const double up : {1.0, -1.0, 2.0}) {
    SCOPED_TRACE("up " + std::to_string(up));
    const StepResponse r = FlyStep(vp, 0.3, Eigen::Vector3d(0, 0, up), 4.0);
    EXPECT_LT(r.peak, 1.15 * std::fabs(up));
    ASSERT_GE(r.t95, 0.0);
    EXPECT_LE(r.t95, 2.0);
    EXPECT_LT(r.final_error, 0.05);
  }
}

// ---------------------------------------------------------------- yaw rate

TEST(YawRate, TurnsAtTheCommandedRate) {
  const VehicleParams vp = ShippedVehicle();
  for (const double rate : {vp.teleop.yaw_rate, -vp.teleop.yaw_rate, 1.5}) {
    SCOPED_TRACE("yaw rate " + std::to_string(rate));
    const Eigen::Vector3d p0(0, 0, 5);
    FlightSim sim(vp, OpenWorld(), p0, 0.4);
    // Unwrapped yaw samples after the transient (t >= 1 s).
    std::vector<double> ts, ys;
    double prev = sim.yaw(), unwrapped = prev;
    double drift = 0.0;
    while (sim.t() < 5.0) {
      sim.Velocity(Cmd(Eigen::Vector3d::Zero(), rate));
      const double y = sim.yaw();
      unwrapped += std::remainder(y - prev, 2 * M_PI);
      prev = y;
      if (sim.t() >= 1.0) {
        ts.push_back(sim.t());
        ys.push_back(unwrapped);
      }
      drift = std::max(drift, (sim.body().p_W - p0).norm());
    }
    // Least-squares slope.
    const double n = static_cast<double>(ts.size());
    double st = 0, sy = 0, stt = 0, sty = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
      st += ts[i];
      sy += ys[i];
      stt += ts[i] * ts[i];
      sty += ts[i] * ys[i];
    }
    const double slope = (n * sty - st * sy) / (n * stt - st * st);
    EXPECT_NEAR(slope, rate, 0.05 * std::fabs(rate));
    EXPECT_LT(drift, 0.05) << "an in-place yaw should not move the vehicle much";
  }
}

// ---------------------------------------------------------------- free fall

TEST(FreeFall, RotorsOffFallsAtG) {
  VehicleParams vp = ShippedVehicle();
  vp.linear_drag.setZero();  // no air drag: pure ballistic
  const Eigen::Vector3d p0(3, 4, 10);
  FlightSim sim(vp, OpenWorld(), p0, 0.7);
  sim.physics().SetRotorForcesEnabled(false);
  while (sim.t() < 0.5 - 1e-9) {
    sim.Coast();
    const double t = sim.t();
    const Eigen::Vector3d expect = p0 - Eigen::Vector3d(0, 0, 0.5 * kG * t * t);
    ASSERT_NEAR(sim.body().p_W.z(), expect.z(), 0.01) << "t = " << t;
    ASSERT_NEAR(sim.body().v_W.z(), -kG * t, 1e-3) << "t = " << t;
    ASSERT_NEAR(sim.body().p_W.x(), p0.x(), 1e-6);
    ASSERT_NEAR(sim.body().p_W.y(), p0.y(), 1e-6);
  }
  EXPECT_NEAR(sim.t(), 0.5, 1e-9);
}

TEST(FreeFall, RotorForcesBackOnHoldTheVehicleUp) {
  // The switch is a switch: with forces on the same harness hovers (guards the test above
  // from passing because the controller is broken the same way).
  VehicleParams vp = ShippedVehicle();
  vp.linear_drag.setZero();
  const Eigen::Vector3d p0(0, 0, 10);
  FlightSim sim(vp, OpenWorld(), p0, 0.0);
  sim.physics().SetRotorForcesEnabled(false);
  for (int i = 0; i < 25; ++i) sim.Coast();
  sim.physics().SetRotorForcesEnabled(true);
  while (sim.t() < 4.0) sim.Velocity(Cmd(Eigen::Vector3d::Zero()));
  EXPECT_LT(sim.body().v_W.norm(), 0.05);
  EXPECT_GT(sim.body().p_W.z(), 9.0);
}

// ---------------------------------------------------------------- tracking mode

/// Degree-7 polynomial (increasing powers) from (p0, v0, 0, 0) at 0 to (p1, 0, 0, 0) at T.
Eigen::Matrix<double, 8, 1> StopPolynomial(double p0, double v0, double p1, double T) {
  Eigen::Matrix<double, 8, 8> A = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> b;
  auto row = [&](int r, double t, int d) {
    for (int k = d; k < 8; ++k) {
      double f = 1.0;
      for (int m = 0; m < d; ++m) f *= (k - m);
      A(r, k) = f * std::pow(t, k - d);
    }
  };
  for (int d = 0; d < 4; ++d) {
    row(d, 0.0, d);
    row(4 + d, T, d);
  }
  b << p0, v0, 0, 0, p1, 0, 0, 0;
  return A.fullPivLu().solve(b);
}

double PolyEval(const Eigen::Matrix<double, 8, 1>& c, double t, int d) {
  double s = 0.0;
  for (int k = d; k < 8; ++k) {
    double f = 1.0;
    for (int m = 0; m < d; ++m) f *= (k - m);
    s += c[k] * f * std::pow(t, k - d);
  }
  return s;
}

TEST(Tracking, FollowsASmoothStopFromTwoMetresPerSecondWithinFiveCentimetres) {
  const VehicleParams vp = ShippedVehicle();
  for (const double heading : {0.0, 1.2, -2.4}) {
    SCOPED_TRACE("heading " + std::to_string(heading));
    FlightSim sim(vp, OpenWorld(), Eigen::Vector3d(0, 0, 5), heading);
    const Eigen::Vector3d u(std::cos(heading), std::sin(heading), 0.0);
    // Cruise at 2 m/s in velocity mode until steady.
    while (sim.t() < 3.0) sim.Velocity(Cmd(2.0 * u));
    const Eigen::Vector3d p0 = sim.body().p_W;
    const double v0 = sim.body().v_W.dot(u);
    ASSERT_NEAR(v0, 2.0, 0.05);
    const double T = 2.0, D = 0.5 * v0 * T;
    const auto c = StopPolynomial(0.0, v0, D, T);
    const double t0 = sim.t(), yaw0 = sim.yaw();
    double worst = 0.0;
    while (sim.t() < t0 + T + 1.0) {
      const double tau = std::min(sim.t() - t0, T);
      safety::TrackingReference ref;
      ref.p_W = p0 + PolyEval(c, tau, 0) * u;
      ref.v_W = (sim.t() - t0 < T ? PolyEval(c, tau, 1) : 0.0) * u;
      ref.a_W = (sim.t() - t0 < T ? PolyEval(c, tau, 2) : 0.0) * u;
      ref.j_W = (sim.t() - t0 < T ? PolyEval(c, tau, 3) : 0.0) * u;
      ref.yaw = yaw0;
      ref.yaw_rate = 0.0;
      sim.Track(ref);
      const double tn = std::min(sim.t() - t0, T);
      const Eigen::Vector3d p_ref = p0 + PolyEval(c, tn, 0) * u;
      worst = std::max(worst, (sim.body().p_W - p_ref).norm());
    }
    EXPECT_LT(worst, 0.05) << "tracking error";
    EXPECT_LT(sim.body().v_W.norm(), 0.05) << "not at rest after the stop";
    EXPECT_NEAR((sim.body().p_W - p0).dot(u), D, 0.05);
  }
}

// ---------------------------------------------------------------- first contact

// Distance from the hull (four rotor discs, the vehicle nearly level) to a vertical
// cylinder: an independent model of when contact must happen.
double HullToCylinder(const VehicleParams& vp, const BodyState& b, const Obstacle& cyl) {
  double best = 1e9;
  const Eigen::Matrix3d R = b.q_WB.toRotationMatrix();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d c = b.p_W + R * vp.RotorPosition(i);
    const double d = (c.head<2>() - cyl.origin_W.head<2>()).norm() - vp.rotor_radius - cyl.radius;
    best = std::min(best, d);
  }
  return best;
}

TEST(Contact, FirstContactWithACylinderIsOnItsSurfaceWhenTheHullReachesIt) {
  const VehicleParams vp = ShippedVehicle();
  World w = OpenWorld();
  w.start_W = Eigen::Vector3d(0, 0, 1.5);
  Obstacle cyl;
  cyl.type = Obstacle::Type::kCylinder;
  cyl.origin_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  cyl.radius = 0.3;
  cyl.height = 5.0;
  cyl.name = "cylinder#0";
  w.obstacles.push_back(cyl);

  // -45 degrees puts rotor 0 straight ahead: the hull's reach is then Radius().
  for (const double yaw_deg : {-45.0, 0.0, 30.0}) {
    for (const double speed : {1.0, 2.0}) {
      for (const double y_offset : {0.0, 0.2}) {
        SCOPED_TRACE("yaw " + std::to_string(yaw_deg) + " speed " + std::to_string(speed) +
                     " offset " + std::to_string(y_offset));
        FlightSim sim(vp, w, Eigen::Vector3d(0, y_offset, 1.5), yaw_deg * kDeg);
        long predicted = -1;
        Contact contact;
        BodyState at_contact;
        // Before contact only thrust and drag act: at most 2.5 g of thrust, well under
        // 0.2 m/s of velocity change per 4 ms step. A larger jump is an unreported contact.
        double max_dv = 0.0;
        Eigen::Vector3d v_prev = sim.body().v_W;
        while (sim.t() < 8.0) {
          sim.Velocity(Cmd(Eigen::Vector3d(speed, 0, 0)));
          const bool touching_now = sim.physics().FirstContact().touching;
          if (!touching_now) max_dv = std::max(max_dv, (sim.body().v_W - v_prev).norm());
          v_prev = sim.body().v_W;
          // 1 mm: the hull model ignores the small tilt and the shapes' 2 mm margins.
          if (predicted < 0 && HullToCylinder(vp, sim.body(), cyl) <= 1e-3) predicted = sim.steps();
          contact = sim.physics().FirstContact();
          if (contact.touching) {
            at_contact = sim.body();
            break;
          }
        }
        ASSERT_TRUE(contact.touching) << "never touched the cylinder";
        EXPECT_LT(max_dv, 0.2) << "the velocity jumped by " << max_dv
                               << " m/s in one step before any contact was reported";
        EXPECT_EQ(contact.object, "cylinder#0");
        // The hull model says contact when the rotor discs reach the surface; allow a few
        // steps (a step is 4 to 8 mm here).
        ASSERT_GE(predicted, 0) << "contact reported before the hull reached the surface at "
                                << HullToCylinder(vp, at_contact, cyl) << " m";
        EXPECT_LE(std::labs(sim.steps() - predicted), 3)
            << "contact at t = " << sim.t() << " s, the hull reached the surface at "
            << predicted * sim.dt() << " s";
        EXPECT_NEAR(cyl.SignedDistance(contact.p_W), 0.0, 0.02)
            << "contact point " << contact.p_W.transpose() << " is not on the cylinder";
        // And on the vehicle: within the hull's reach of its centre.
        EXPECT_LE((contact.p_W - at_contact.p_W).norm(), vp.Radius() + 0.02);
        if (yaw_deg == -45.0 && y_offset == 0.0) {
          // Head-on with a rotor leading: the centre is Radius() from the surface.
          EXPECT_NEAR(cyl.SignedDistance(at_contact.p_W), vp.Radius(), 0.02);
        }
      }
    }
  }
}

TEST(Contact, TouchingTheGroundIsAContactWithTheGround) {
  const VehicleParams vp = ShippedVehicle();
  World w = OpenWorld();
  FlightSim sim(vp, w, Eigen::Vector3d(0, 0, 1.0), 0.0);
  Contact c;
  while (sim.t() < 5.0 && !c.touching) {
    sim.Velocity(Cmd(Eigen::Vector3d(0, 0, -1.0)));
    c = sim.physics().FirstContact();
  }
  ASSERT_TRUE(c.touching);
  EXPECT_EQ(c.object, "ground");
  EXPECT_NEAR(c.p_W.z(), 0.0, 0.02);
}

}  // namespace
}  // namespace skystop
