// The plant against a second, independent model (Drake's habit): the mixer, the rotor model
// and what Bullet does with the forces the plant applies, each checked over 1,000 random
// states against equations written out here by hand from the vehicle's description (an X
// quadrotor, rotor i at 45 + 90 i degrees, spins alternating, thrust kf w^2, drag torque
// k_m per newton of thrust, linear body-axis drag, Newton-Euler rigid-body motion). The test
// calls none of the plant's geometry (RotorPosition, the mixer's matrix) to build its model.
#include "engine/physics.h"
#include "engine/vehicle.h"
#include "test_util.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace skystop {
namespace {

using testing::OpenWorld;
using testing::ShippedVehicle;

/// The vehicle's constants as the hand model needs them.
struct HandModel {
  double m, kf, km, l, zr;  ///< mass, thrust coefficient, drag torque ratio, arm / sqrt 2, rotor height
  Eigen::Vector3d inertia, drag;
  explicit HandModel(const VehicleParams& p)
      : m(p.mass),
        // All four rotors at full speed give thrust_to_weight times the weight.
        kf(p.thrust_to_weight * p.mass * 9.81 / (4 * p.max_rotor_speed * p.max_rotor_speed)),
        km(p.drag_torque_ratio),
        l(p.arm_length / std::sqrt(2.0)),
        zr(p.rotor_z),
        inertia(p.inertia),
        drag(p.linear_drag) {}
  // Rotor i's arm signs: 0 front-left (+,+), 1 rear-left (-,+), 2 rear-right (-,-),
  // 3 front-right (+,-); spins +1 (CCW from above), -1, +1, -1.
  static constexpr double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1}, spin[4] = {1, -1, 1, -1};
  /// Collective thrust and body torques of four rotor thrusts.
  Eigen::Vector4d Wrench(const std::array<double, 4>& f) const {
    Eigen::Vector4d u = Eigen::Vector4d::Zero();
    for (int i = 0; i < 4; ++i) {
      u[0] += f[i];
      u[1] += sy[i] * l * f[i];   // (r x f e_z).x = y f
      u[2] += -sx[i] * l * f[i];  // (r x f e_z).y = -x f
      u[3] += -spin[i] * km * f[i];  // a CCW rotor's reaction turns the body CW
    }
    return u;
  }
  /// The inverse, solved by hand for this layout.
  std::array<double, 4> Thrusts(double T, const Eigen::Vector3d& M) const {
    const double a = T / 4, b = M.x() / (4 * l), c = M.y() / (4 * l), d = M.z() / (4 * km);
    return {a + b - c - d, a + b + c + d, a - b + c - d, a - b - c + d};
  }
};
constexpr double HandModel::sx[4], HandModel::sy[4], HandModel::spin[4];

TEST(Plant, MixerGivesTheRequestedWrenchWithinTheRotorsRange) {
  const VehicleParams vp = ShippedVehicle();
  const HandModel h(vp);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const double fmin = h.kf * vp.min_rotor_speed * vp.min_rotor_speed;
  const double fmax = h.kf * vp.max_rotor_speed * vp.max_rotor_speed;
  int unsaturated = 0, saturated = 0;
  for (int k = 0; k < 1000; ++k) {
    const double T = vp.mass * 9.81 * (1.0 + 0.8 * U(rng));
    const Eigen::Vector3d M(0.4 * U(rng), 0.4 * U(rng), 0.08 * U(rng));
    const std::array<double, 4> w = Mix(vp, T, M);
    std::array<double, 4> f;
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(w[i], vp.min_rotor_speed - 1e-9);
      ASSERT_LE(w[i], vp.max_rotor_speed + 1e-9);
      f[i] = h.kf * w[i] * w[i];
    }
    const Eigen::Vector4d got = h.Wrench(f);
    const std::array<double, 4> want_f = h.Thrusts(T, M);
    bool fits = true;
    for (double x : want_f) fits = fits && x >= fmin && x <= fmax;
    if (fits) {
      ++unsaturated;
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(f[i], want_f[i], 1e-9 * fmax) << "case " << k << " rotor " << i;
      EXPECT_NEAR(got[0], T, 1e-9);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(got[1 + j], M[j], 1e-9) << "case " << k;
      continue;
    }
    // Saturated: yaw is given up first. When thrust, roll and pitch alone fit, they are
    // exact and the yaw torque is cut towards zero (never reversed, never grown).
    ++saturated;
    const std::array<double, 4> no_yaw = h.Thrusts(T, Eigen::Vector3d(M.x(), M.y(), 0));
    bool rp_fits = true;
    for (double x : no_yaw) rp_fits = rp_fits && x >= fmin && x <= fmax;
    if (!rp_fits) continue;
    EXPECT_NEAR(got[0], T, 1e-9) << "case " << k;
    EXPECT_NEAR(got[1], M.x(), 1e-9) << "case " << k;
    EXPECT_NEAR(got[2], M.y(), 1e-9) << "case " << k;
    EXPECT_LE(std::fabs(got[3]), std::fabs(M.z()) + 1e-12) << "case " << k;
    EXPECT_GE(got[3] * M.z(), -1e-15) << "case " << k;
  }
  EXPECT_GT(unsaturated, 300);
  EXPECT_GT(saturated, 50);
}

TEST(Plant, RotorsFollowTheExactFirstOrderResponseClampedToTheirRange) {
  const VehicleParams vp = ShippedVehicle();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  const double dt = vp.Dt(), tau = vp.motor_time_constant;
  for (int k = 0; k < 1000; ++k) {
    RotorState r;
    std::array<double, 4> w0, cmd;
    for (int i = 0; i < 4; ++i) {
      w0[i] = r.omega[i] = vp.min_rotor_speed + U(rng) * (vp.max_rotor_speed - vp.min_rotor_speed);
      cmd[i] = -500 + U(rng) * (vp.max_rotor_speed + 1000);  // beyond the range on both sides
    }
    const int n = 1 + k % 20;
    for (int s = 0; s < n; ++s) StepRotors(vp, cmd, dt, &r);
    for (int i = 0; i < 4; ++i) {
      const double c = std::min(std::max(cmd[i], vp.min_rotor_speed), vp.max_rotor_speed);
      // w(t) = c + (w0 - c) exp(-t / tau), at t = n dt.
      const double want = c + (w0[i] - c) * std::exp(-n * dt / tau);
      EXPECT_NEAR(r.omega[i], want, 1e-9 * vp.max_rotor_speed) << "case " << k << " rotor " << i;
    }
  }
  const RotorState at{{1000, 1200, 1400, 1600}, {}};
  const std::array<double, 4> f = RotorThrusts(vp, at);
  const HandModel h(vp);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(f[i], h.kf * at.omega[i] * at.omega[i], 1e-12);
}

/// A random unit quaternion (uniform on SO(3): Shoemake's method).
Eigen::Quaterniond RandomRotation(std::mt19937_64* rng) {
  std::uniform_real_distribution<double> U(0, 1);
  const double u1 = U(*rng), u2 = U(*rng), u3 = U(*rng);
  return Eigen::Quaterniond(std::sqrt(1 - u1) * std::sin(2 * M_PI * u2), std::sqrt(1 - u1) * std::cos(2 * M_PI * u2),
                            std::sqrt(u1) * std::sin(2 * M_PI * u3), std::sqrt(u1) * std::cos(2 * M_PI * u3));
}

TEST(Plant, OneBulletStepMovesTheBodyAsNewtonEulerSays) {
  const VehicleParams vp = ShippedVehicle();
  const HandModel h(vp);
  const World w = OpenWorld();
  Physics physics(w, vp);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  const double dt = vp.Dt(), g = 9.81;
  const Eigen::Matrix3d I_B = h.inertia.asDiagonal();
  double worst_v = 0, worst_p = 0, worst_w = 0;
  for (int k = 0; k < 1000; ++k) {
    BodyState s;
    s.p_W = Eigen::Vector3d(20 * U(rng), 20 * U(rng), 30 + 10 * P(rng));  // far from the ground
    s.q_WB = RandomRotation(&rng);
    s.v_W = 6 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    s.w_B = 8 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    RotorState rotors;
    for (int i = 0; i < 4; ++i) rotors.omega[i] = vp.min_rotor_speed + P(rng) * (vp.max_rotor_speed - vp.min_rotor_speed);
    physics.SetBody(s);
    physics.Step(rotors, dt);
    const BodyState e = physics.Body();

    // The hand model: thrusts along body z, the wrench of the rotors, drag on the body-axis
    // velocity, gravity; then one semi-implicit Euler step (Bullet's integrator: velocity
    // first, the position moved by the new velocity).
    const Eigen::Matrix3d R = s.q_WB.normalized().toRotationMatrix();
    std::array<double, 4> f;
    for (int i = 0; i < 4; ++i) f[i] = h.kf * rotors.omega[i] * rotors.omega[i];
    const Eigen::Vector4d u = h.Wrench(f);
    const Eigen::Vector3d v_B = R.transpose() * s.v_W;
    const Eigen::Vector3d drag_W = R * Eigen::Vector3d(-h.drag.x() * v_B.x(), -h.drag.y() * v_B.y(), -h.drag.z() * v_B.z());
    const Eigen::Vector3d F_W = R * Eigen::Vector3d(0, 0, u[0]) + drag_W + Eigen::Vector3d(0, 0, -h.m * g);
    const Eigen::Vector3d v1 = s.v_W + dt * F_W / h.m;
    const Eigen::Vector3d p1 = s.p_W + dt * v1;
    // Rotation: body torques of the thrusts about the centre of mass (the rotor plane's height
    // adds nothing: the thrusts are parallel to body z) and the drag torques; Euler's
    // equations I dw/dt = tau - w x I w. Bullet's step (with its implicit gyroscopic option):
    // the torque's impulse dt I^-1 tau, plus the change one Newton step of the implicit
    // torque-free equation I (w1 - w0) + dt w1 x I w1 = 0 makes from w0, in the body frame
    // (for this axisymmetric body the equation is linear once w_z is fixed: one step solves it).
    const Eigen::Vector3d tau_B(u[1], u[2], u[3]);
    auto skew = [](const Eigen::Vector3d& x) {
      Eigen::Matrix3d m;
      m << 0, -x.z(), x.y(), x.z(), 0, -x.x(), -x.y(), x.x(), 0;
      return m;
    };
    const Eigen::Vector3d& w0 = s.w_B;
    const Eigen::Matrix3d J = I_B + dt * (skew(w0) * I_B - skew(I_B * w0));
    const Eigen::Vector3d w_gyro = w0 - J.inverse() * (dt * w0.cross(I_B * w0));
    const Eigen::Vector3d w1 = w_gyro + dt * I_B.inverse() * tau_B;
    // Bullet keeps w in the world frame; the body rates it reports are in the new attitude.
    const Eigen::Vector3d w1_W = R * w1;
    const Eigen::Vector3d got_w_W = e.q_WB.toRotationMatrix() * e.w_B;
    worst_v = std::max(worst_v, (e.v_W - v1).norm());
    worst_p = std::max(worst_p, (e.p_W - p1).norm());
    worst_w = std::max(worst_w, (got_w_W - w1_W).norm());
    ASSERT_LT((e.v_W - v1).norm(), 1e-9) << "case " << k;
    ASSERT_LT((e.p_W - p1).norm(), 1e-9) << "case " << k;
    ASSERT_LT((got_w_W - w1_W).norm(), 1e-9) << "case " << k << ": " << got_w_W.transpose() << " vs "
                                              << w1_W.transpose();
    // The attitude turns by the new rate over the step.
    const Eigen::Quaterniond dq(Eigen::AngleAxisd(w1_W.norm() * dt, w1_W.norm() > 0 ? w1_W.normalized() : Eigen::Vector3d::UnitZ()));
    const Eigen::Quaterniond q1 = (dq * s.q_WB.normalized()).normalized();
    ASSERT_LT(q1.angularDistance(e.q_WB), 1e-5) << "case " << k;
  }
  std::printf("plant vs hand model over 1000 states: |dv| %.2e m/s, |dp| %.2e m, |dw| %.2e rad/s at worst\n",
              worst_v, worst_p, worst_w);
}

}  // namespace
}  // namespace skystop
