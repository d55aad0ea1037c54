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

/// What changes in a Bullet world in flight, as Physics::Save() found it: the vehicle body
/// exactly as Bullet holds it (not Body()'s rounded view), the contact points Bullet keeps
/// from step to step (its solver warm-starts from them), and the faults' rotor factors and
/// wind. Immutable once taken, so copies share it; Physics::Restore() puts it back.
struct PhysicsSnapshot;
struct PhysicsState {
  std::shared_ptr<const PhysicsSnapshot> snapshot;
  /// Contact points Bullet kept between the vehicle and anything (0 in free flight).
  int ContactPoints() const;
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
  /// The state that changes in flight (see PhysicsState).
  PhysicsState Save() const;
  /// Puts back a state Save() took from this Physics (or one built from the same world and
  /// vehicle): the next Step() computes what it computed after Save(), bit for bit. Bullet's
  /// contact cache is rebuilt (the vehicle's pairs found again, the kept contact points
  /// copied back), and manifolds are solved in a canonical order (see physics.cpp), so
  /// nothing depends on the order Bullet happened to discover the pairs in.
  void Restore(const PhysicsState& state);
  /// The contact of the vehicle with anything after the last Step(): of the points that
  /// count as touching, the deepest.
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
