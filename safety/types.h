#pragma once
// Plain data shared by the safety module and the engine: the vehicle state the safety
// module sees, the pilot's command, and the reference the controller tracks.

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace skystop::safety {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The vehicle's estimated state, world frame (z up), SI units. Starts invalid (NaN).
struct VehicleState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Constant(kNaN);  ///< position (m)
  Eigen::Vector3d v_W = Eigen::Vector3d::Constant(kNaN);  ///< velocity (m/s)
  Eigen::Vector3d a_W = Eigen::Vector3d::Constant(kNaN);  ///< acceleration (m/s^2)
  Eigen::Vector3d j_W = Eigen::Vector3d::Constant(kNaN);  ///< jerk (m/s^3)
  double yaw = kNaN;                                      ///< heading (rad)
  double yaw_rate = kNaN;                                 ///< heading rate (rad/s)
  /// True once every field holds a number.
  bool IsValid() const {
    return p_W.allFinite() && v_W.allFinite() && a_W.allFinite() && j_W.allFinite() &&
           std::isfinite(yaw) && std::isfinite(yaw_rate);
  }
};

/// The operator's stick command, resolved into the world frame: a velocity and a yaw rate.
struct VelocityCommand {
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< desired velocity (m/s)
  double yaw_rate = 0.0;                          ///< desired heading rate (rad/s)
};

/// A full flat-output reference for the controller's tracking mode.
struct TrackingReference {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d j_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double yaw_rate = 0.0;
};

}  // namespace skystop::safety
