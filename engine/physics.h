#pragma once
// Bullet rigid-body physics, owned through RAII: the static arena (obstacles as exact
// primitive shapes and the ground plane) and the quadrotor, whose collision hull is its
// body plus the four rotor discs. Fixed time step; forces are applied at the rotor positions.

#include "engine/controller.h"
#include "engine/vehicle.h"
#include "engine/world.h"

#include <memory>
#include <string>

namespace skystop {

/// The first contact of a step, if any.
struct Contact {
  bool touching = false;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< contact point on the vehicle
  std::string object;                             ///< "ground" or the obstacle's name
};

/// One Bullet world holding an arena and one quadrotor.
class Physics {
 public:
  Physics(const World& world, const VehicleParams& params);
  ~Physics();
  Physics(const Physics&) = delete;
  Physics& operator=(const Physics&) = delete;

  /// Places the vehicle at rest, level, at p with heading yaw; rotors at hover speed.
  void Reset(const Eigen::Vector3d& p_W, double yaw, RotorState* rotors);
  /// Applies rotor thrusts and drag torques at the rotors, aerodynamic drag, then advances
  /// one fixed step dt.
  void Step(const RotorState& rotors, double dt);
  BodyState Body() const;
  /// Places the vehicle in `state` (pose, velocity, body rates), forces cleared: the inverse
  /// of Body() (Body() after SetBody(s) gives s, up to the quaternion's rounding).
  void SetBody(const BodyState& state);
  /// The first contact of the vehicle with anything after the last Step().
  Contact FirstContact() const;
  /// Turns gravity-only free flight on (rotor forces ignored) for tests.
  void SetRotorForcesEnabled(bool enabled);
  /// Faults (engine/faults.h): rotor i gives `factor` of its thrust (and drag torque); the
  /// air moves at wind_W, and the drag acts on the velocity relative to it.
  void SetRotorFactor(int i, double factor);
  void SetWind(const Eigen::Vector3d& wind_W);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop
