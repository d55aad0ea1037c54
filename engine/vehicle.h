#pragma once
// The quadrotor model: constant parameters, four rotors with first-order motor dynamics and
// saturation, thrust and drag torque proportional to rotor speed squared, and the mixer
// that turns a collective thrust and body torques into rotor speed commands. X layout:
// rotor i sits at angle 45 + 90 i degrees from the body x axis (front-left first).

#include <Eigen/Core>

#include <array>
#include <string>

namespace skystop {

/// Cascaded controller gains and the flight envelope (all SI).
struct ControlParams {
  double kp_pos = 8.0;             ///< position gain (1/s^2)
  double kv_vel = 5.5;             ///< velocity gain (1/s)
  double att_bandwidth = 20.0;     ///< roll/pitch natural frequency (rad/s)
  double yaw_bandwidth = 6.0;      ///< yaw natural frequency (rad/s)
  double att_damping = 0.9;        ///< attitude damping ratio
  double max_tilt = 55.0 * M_PI / 180.0;  ///< thrust tilt limit (rad)
  double max_speed = 8.0;          ///< envelope on any commanded velocity (m/s)
  double max_accel_xy = 4.0;       ///< velocity-mode horizontal acceleration limit (m/s^2)
  double max_accel_z = 3.0;        ///< velocity-mode vertical acceleration limit (m/s^2)
  double velocity_time_constant = 0.25;  ///< velocity-mode reference lag (s)
  double max_yaw_rate = 170.0 * M_PI / 180.0;  ///< envelope on any commanded yaw rate (rad/s)
  double leash = 0.6;              ///< max position-reference lead in velocity mode (m)
};

/// Stick scaling for teleoperation: full deflection gives these (the paper's group's setup).
struct TeleopParams {
  double forward_speed = 2.0;   ///< m/s
  double lateral_speed = 2.0;   ///< m/s
  double vertical_speed = 1.0;  ///< m/s
  double yaw_rate = 43.0 * M_PI / 180.0;  ///< rad/s (0.75)
};

/// Everything constant about the vehicle (assets/vehicle.yaml).
struct VehicleParams {
  double mass = 1.0;                                        ///< kg
  Eigen::Vector3d inertia = Eigen::Vector3d(0.0049, 0.0049, 0.0088);  ///< principal, kg m^2
  double arm_length = 0.09;        ///< centre to rotor axis (m)
  double rotor_radius = 0.0635;    ///< m (5 inch propellers): 0.307 m across
  double body_size_xy = 0.10;      ///< central body edge (m)
  double body_height = 0.05;       ///< m
  double rotor_height = 0.015;     ///< thickness of the rotor disc in the collision hull (m)
  double rotor_z = 0.03;           ///< rotor plane above the centre of mass (m)
  double thrust_to_weight = 2.5;   ///< sets the rotor thrust coefficient with max_rotor_speed
  double max_rotor_speed = 2500.0; ///< rad/s
  double min_rotor_speed = 80.0;   ///< idle (rad/s)
  double drag_torque_ratio = 0.016;///< drag torque / thrust (m)
  double motor_time_constant = 0.02;  ///< s
  Eigen::Vector3d linear_drag = Eigen::Vector3d(0.25, 0.25, 0.35);  ///< N per m/s, body axes
  double physics_rate_hz = 250.0;  ///< fixed physics and control step rate
  ControlParams control;
  TeleopParams teleop;

  double Dt() const { return 1.0 / physics_rate_hz; }
  double Radius() const { return arm_length + rotor_radius; }  ///< half the span (m)
  double ThrustCoefficient() const;  ///< kf: thrust = kf * omega^2 (N s^2)
  double MaxThrust() const { return thrust_to_weight * mass * 9.81; }  ///< all rotors (N)
  Eigen::Vector3d RotorPosition(int i) const;  ///< body frame, relative to the centre of mass
  double RotorSpin(int i) const { return (i % 2 == 0) ? 1.0 : -1.0; }  ///< +1: CCW from above
};

/// The four rotors' state: speeds, spin angles (for drawing), and their first-order response.
struct RotorState {
  std::array<double, 4> omega{};  ///< rad/s
  std::array<double, 4> angle{};  ///< rad, integrated spin (drawing only)
};

/// Advances the rotors by dt towards the commanded speeds (exact first-order step, saturated).
void StepRotors(const VehicleParams& params, const std::array<double, 4>& omega_cmd, double dt,
                RotorState* rotors);

/// Maps collective thrust (N) and body torques (N m) to rotor speed commands, saturating by
/// giving up yaw torque first.
std::array<double, 4> Mix(const VehicleParams& params, double thrust, const Eigen::Vector3d& torque_B);

/// Thrust (N, along body z) of each rotor at its current speed.
std::array<double, 4> RotorThrusts(const VehicleParams& params, const RotorState& rotors);

}  // namespace skystop
