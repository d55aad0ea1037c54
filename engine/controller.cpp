#include "engine/controller.h"

#include "engine/angles.h"

#include <algorithm>
#include <cmath>

namespace skystop {
namespace {

constexpr double kG = 9.81;


Eigen::Vector3d ClampNorm(const Eigen::Vector3d& v, double max) {
  const double n = v.norm();
  return n > max ? Eigen::Vector3d(v * (max / n)) : v;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return Eigen::Vector3d(m(2, 1), m(0, 2), m(1, 0));
}

/// The geometric attitude controller and mixer, shared by both modes.
std::array<double, 4> AttitudeAndMix(const VehicleParams& p, Eigen::Vector3d a_des,
                                     const Eigen::Vector3d& jerk_W, double yaw_des,
                                     double yaw_rate_des, const BodyState& body,
                                     ControllerState* s) {
  const ControlParams& c = p.control;
  // Thrust direction with a tilt limit: keep the vertical part, shrink the horizontal.
  Eigen::Vector3d F = p.mass * (a_des + Eigen::Vector3d(0, 0, kG));
  F.z() = std::max(F.z(), 0.2 * p.mass * kG);
  const double max_h = F.z() * std::tan(c.max_tilt);
  const double h = F.head<2>().norm();
  if (h > max_h) F.head<2>() *= max_h / h;
  s->a_des_W = F / p.mass - Eigen::Vector3d(0, 0, kG);

  const Eigen::Matrix3d R = body.q_WB.toRotationMatrix();
  const Eigen::Vector3d b3d = F.normalized();
  const Eigen::Vector3d b1c(std::cos(yaw_des), std::sin(yaw_des), 0.0);
  const Eigen::Vector3d b2d = b3d.cross(b1c).normalized();
  const Eigen::Vector3d b1d = b2d.cross(b3d);
  Eigen::Matrix3d Rd;
  Rd << b1d, b2d, b3d;

  const double thrust = std::min(F.dot(R.col(2)), p.MaxThrust());
  const Eigen::Vector3d eR = 0.5 * Vee(Rd.transpose() * R - R.transpose() * Rd);
  // Feed-forward body rates from the reference jerk (differential flatness) and yaw rate.
  const double f_mass = std::max(F.norm() / p.mass, 1e-3);
  const Eigen::Vector3d hw = (jerk_W - b3d.dot(jerk_W) * b3d) / f_mass;
  const Eigen::Vector3d wd_D(-hw.dot(b2d), hw.dot(b1d), yaw_rate_des * b3d.z());
  const Eigen::Vector3d wd_B = R.transpose() * Rd * wd_D;
  const Eigen::Vector3d eW = body.w_B - wd_B;
  const Eigen::Vector3d J = p.inertia;
  const Eigen::Vector3d wn(c.att_bandwidth, c.att_bandwidth, c.yaw_bandwidth);
  const Eigen::Vector3d kR = J.cwiseProduct(wn.cwiseProduct(wn));
  const Eigen::Vector3d kW = J.cwiseProduct(2.0 * c.att_damping * wn);
  const Eigen::Vector3d Jw = J.cwiseProduct(body.w_B);
  const Eigen::Vector3d tau = -kR.cwiseProduct(eR) - kW.cwiseProduct(eW) + body.w_B.cross(Jw);
  s->thrust = thrust;
  s->torque_B = tau;
  return Mix(p, thrust, tau);
}

}  // namespace

double YawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

void ResetController(const BodyState& body, double yaw, ControllerState* s) {
  *s = ControllerState();
  s->initialised = true;
  s->p_ref = body.p_W;
  s->v_ref = body.v_W;
  s->yaw_ref = yaw;
}

std::array<double, 4> VelocityStep(const VehicleParams& p, const safety::VelocityCommand& cmd,
                                   const BodyState& body, double dt, ControllerState* s) {
  const ControlParams& c = p.control;
  if (!s->initialised) ResetController(body, YawOf(body.q_WB), s);
  if (s->tracking) {
    // Hand-back from tracking: start the reference where the vehicle is, as it moves.
    s->p_ref = body.p_W;
    s->v_ref = body.v_W;
    s->tracking = false;
  }
  const Eigen::Vector3d v_cmd = ClampNorm(cmd.v_W, c.max_speed);
  const double yaw_rate = std::clamp(cmd.yaw_rate, -c.max_yaw_rate, c.max_yaw_rate);
  // First-order approach to the command, with separate horizontal and vertical limits.
  Eigen::Vector3d a = (v_cmd - s->v_ref) / c.velocity_time_constant;
  Eigen::Vector3d a_xy(a.x(), a.y(), 0.0);
  a_xy = ClampNorm(a_xy, c.max_accel_xy);
  a = Eigen::Vector3d(a_xy.x(), a_xy.y(), std::clamp(a.z(), -c.max_accel_z, c.max_accel_z));
  // Never overshoot the command within one step.
  for (int i = 0; i < 3; ++i) {
    const double dv = v_cmd[i] - s->v_ref[i];
    if (std::fabs(a[i] * dt) > std::fabs(dv)) a[i] = dv / dt;
  }
  s->a_ref = a;
  s->v_ref += a * dt;
  s->p_ref += s->v_ref * dt;
  const Eigen::Vector3d lead = s->p_ref - body.p_W;
  if (lead.norm() > c.leash) s->p_ref = body.p_W + lead.normalized() * c.leash;
  s->yaw_ref = WrapAngle(s->yaw_ref + yaw_rate * dt);
  s->yaw_rate_ref = yaw_rate;

  const Eigen::Vector3d a_des =
      s->a_ref + c.kp_pos * (s->p_ref - body.p_W) + c.kv_vel * (s->v_ref - body.v_W);
  return AttitudeAndMix(p, a_des, Eigen::Vector3d::Zero(), s->yaw_ref, yaw_rate, body, s);
}

std::array<double, 4> TrackingStep(const VehicleParams& p, const safety::TrackingReference& ref,
                                   const BodyState& body, ControllerState* s) {
  const ControlParams& c = p.control;
  if (!s->initialised) ResetController(body, YawOf(body.q_WB), s);
  s->tracking = true;
  s->p_ref = ref.p_W;
  s->v_ref = ref.v_W;
  s->a_ref = ref.a_W;
  s->yaw_ref = WrapAngle(ref.yaw);
  s->yaw_rate_ref = ref.yaw_rate;
  const Eigen::Vector3d a_des =
      ref.a_W + c.kp_pos * (ref.p_W - body.p_W) + c.kv_vel * (ref.v_W - body.v_W);
  return AttitudeAndMix(p, a_des, ref.j_W, s->yaw_ref, ref.yaw_rate, body, s);
}

}  // namespace skystop
