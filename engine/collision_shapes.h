#pragma once
// The Bullet shapes of the true obstacles and of the vehicle's collision hull, built in one
// place: the physics (engine/physics.cpp) simulates them and the hull clearance
// (engine/hull_clearance.h) measures them, so both see the same geometry. Engine-internal:
// only engine sources include Bullet.

#include "engine/vehicle.h"
#include "engine/world.h"

#include <btBulletCollisionCommon.h>

#include <memory>
#include <vector>

namespace skystop {

/// Collision margin of every shape (m): Bullet's default 0.04 m is larger than a rotor disc.
/// Boxes and cylinders keep their outer size (the margin rounds their edges); a sphere's
/// margin is its radius.
constexpr double kShapeMargin = 0.002;

/// An obstacle as an exact primitive shape; *tf_W receives its pose in the world.
std::unique_ptr<btConvexShape> MakeObstacleShape(const Obstacle& o, btTransform* tf_W);

/// One convex part of the hull and its pose in the body frame (origin: the centre of mass).
struct HullPart {
  std::unique_ptr<btConvexShape> shape;
  btTransform tf_B;
};

/// The hull's parts, in the compound's child order: the central body box, then rotor discs
/// 0 to 3 (VehicleParams::RotorPosition).
std::vector<HullPart> MakeHullParts(const VehicleParams& p);

}  // namespace skystop
