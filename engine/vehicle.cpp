#include "engine/vehicle.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace skystop {

double VehicleParams::ThrustCoefficient() const {
  return MaxThrust() / (4.0 * max_rotor_speed * max_rotor_speed);
}

Eigen::Vector3d VehicleParams::RotorPosition(int i) const {
  const double a = M_PI / 4 + i * M_PI / 2;
  return Eigen::Vector3d(arm_length * std::cos(a), arm_length * std::sin(a), rotor_z);
}

void StepRotors(const VehicleParams& p, const std::array<double, 4>& cmd, double dt,
                RotorState* r) {
  const double alpha = 1.0 - std::exp(-dt / p.motor_time_constant);
  for (int i = 0; i < 4; ++i) {
    const double c = std::clamp(cmd[i], p.min_rotor_speed, p.max_rotor_speed);
    r->omega[i] += alpha * (c - r->omega[i]);
    r->angle[i] = std::fmod(r->angle[i] + p.RotorSpin(i) * r->omega[i] * dt, 2 * M_PI);
  }
}

std::array<double, 4> RotorThrusts(const VehicleParams& p, const RotorState& r) {
  const double kf = p.ThrustCoefficient();
  std::array<double, 4> f;
  for (int i = 0; i < 4; ++i) f[i] = kf * r.omega[i] * r.omega[i];
  return f;
}

std::array<double, 4> Mix(const VehicleParams& p, double thrust, const Eigen::Vector3d& tau) {
  // u = A f with u = [T, Mx, My, Mz]; rotor i at (x_i, y_i) gives Mx = y_i f_i,
  // My = -x_i f_i, and a reaction yaw torque -spin_i * k_m f_i.
  Eigen::Matrix4d A;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = p.RotorPosition(i);
    A.col(i) << 1.0, r.y(), -r.x(), -p.RotorSpin(i) * p.drag_torque_ratio;
  }
  const Eigen::Matrix4d Ainv = A.inverse();
  const double kf = p.ThrustCoefficient();
  const double fmax = kf * p.max_rotor_speed * p.max_rotor_speed;
  const double fmin = kf * p.min_rotor_speed * p.min_rotor_speed;
  // Thrust and roll/pitch first; then as much of the yaw torque as keeps every rotor
  // within its range (yaw matters least for staying in the air and on track).
  const Eigen::Vector4d f0 = Ainv * Eigen::Vector4d(thrust, tau.x(), tau.y(), 0.0);
  const Eigen::Vector4d fy = Ainv * Eigen::Vector4d(0.0, 0.0, 0.0, tau.z());
  double scale = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (fy[i] > 1e-12) scale = std::min(scale, std::max(0.0, (fmax - f0[i]) / fy[i]));
    if (fy[i] < -1e-12) scale = std::min(scale, std::max(0.0, (fmin - f0[i]) / fy[i]));
  }
  const Eigen::Vector4d f = f0 + scale * fy;
  std::array<double, 4> omega;
  for (int i = 0; i < 4; ++i) omega[i] = std::sqrt(std::clamp(f[i], fmin, fmax) / kf);
  return omega;
}

}  // namespace skystop
