#include "engine/collision_shapes.h"

#include <algorithm>

namespace skystop {
namespace {

btVector3 Bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

}  // namespace

std::unique_ptr<btConvexShape> MakeObstacleShape(const Obstacle& o, btTransform* tf_W) {
  std::unique_ptr<btConvexShape> s;
  btTransform tf = btTransform::getIdentity();
  switch (o.type) {
    case Obstacle::Type::kCylinder:
      s = std::make_unique<btCylinderShapeZ>(btVector3(o.radius, o.radius, 0.5 * o.height));
      tf.setOrigin(Bt(o.origin_W + Eigen::Vector3d(0, 0, 0.5 * o.height)));
      break;
    case Obstacle::Type::kBox:
      s = std::make_unique<btBoxShape>(Bt(0.5 * o.size));
      tf.setOrigin(Bt(o.origin_W));
      tf.setRotation(btQuaternion(btVector3(0, 0, 1), o.yaw));
      break;
    case Obstacle::Type::kSphere:
      s = std::make_unique<btSphereShape>(o.radius);
      tf.setOrigin(Bt(o.origin_W));
      break;
  }
  s->setMargin(std::min<double>(kShapeMargin, s->getMargin()));
  *tf_W = tf;
  return s;
}

std::vector<HullPart> MakeHullParts(const VehicleParams& p) {
  std::vector<HullPart> parts;
  auto box = std::make_unique<btBoxShape>(btVector3(0.5 * p.body_size_xy, 0.5 * p.body_size_xy, 0.5 * p.body_height));
  box->setMargin(kShapeMargin);
  parts.push_back({std::move(box), btTransform::getIdentity()});
  for (int i = 0; i < 4; ++i) {
    auto disc = std::make_unique<btCylinderShapeZ>(btVector3(p.rotor_radius, p.rotor_radius, 0.5 * p.rotor_height));
    disc->setMargin(kShapeMargin);
    btTransform tf = btTransform::getIdentity();
    tf.setOrigin(Bt(p.RotorPosition(i)));
    parts.push_back({std::move(disc), tf});
  }
  return parts;
}

}  // namespace skystop
