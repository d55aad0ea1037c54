#pragma once
// Cascaded flight control as real autopilots do it: a velocity (or full trajectory)
// reference becomes a desired acceleration; a geometric SE(3) attitude controller (Lee,
// Leok, McClamroch 2010) turns it into collective thrust and body torques; the mixer gives
// rotor speeds.
//
// THE SEAM: the pilot's command never reaches Controller directly. The trial passes it
// through safety::Supervisor, whose output says which of the two modes to fly:
//   pilot -> VelocityCommand -> Supervisor::Step -> {velocity | tracking reference} -> here.

#include "engine/vehicle.h"
#include "safety/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace skystop {

/// The rigid body's true state as the controller sees it (perfect state estimate).
struct BodyState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< body to world
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();              ///< body rates (rad/s)
};

/// Controller memory: the velocity-mode reference it integrates, and the last outputs.
struct ControllerState {
  bool initialised = false;
  bool tracking = false;  ///< the mode of the previous step
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ref = Eigen::Vector3d::Zero();
  double yaw_ref = 0.0;
  double yaw_rate_ref = 0.0;
  double thrust = 0.0;                            ///< last collective thrust (N)
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_des_W = Eigen::Vector3d::Zero();  ///< last desired acceleration
};

/// Resets the controller to hold p at yaw (a vehicle hovering at rest).
void ResetController(const BodyState& body, double yaw, ControllerState* state);

/// One velocity-mode step: limits the command to the envelope, slews the reference with
/// the acceleration limits, and returns rotor speed commands.
std::array<double, 4> VelocityStep(const VehicleParams& params,
                                   const safety::VelocityCommand& cmd, const BodyState& body,
                                   double dt, ControllerState* state);

/// One tracking-mode step: flies the given full reference exactly (feed-forward + feedback;
/// nothing is integrated, so no time step).
std::array<double, 4> TrackingStep(const VehicleParams& params,
                                   const safety::TrackingReference& ref, const BodyState& body,
                                   ControllerState* state);

/// Yaw of a body attitude (rad, about world z, ZYX convention).
double YawOf(const Eigen::Quaterniond& q_WB);

}  // namespace skystop
