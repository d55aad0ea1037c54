#include "engine/hull_clearance.h"

#include "engine/collision_shapes.h"

#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace skystop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

btTransform Pose(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB) {
  const Eigen::Quaterniond q = q_WB.normalized();
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), btVector3(p_W.x(), p_W.y(), p_W.z()));
}

/// Distance between two convex shapes, margins included (negative: penetration depth).
/// False when GJK/EPA found no answer (a degenerate configuration).
bool PairDistance(const btConvexShape* a, const btTransform& tf_a, const btConvexShape* b, const btTransform& tf_b,
                  double* d) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(a, b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput in;
  in.m_transformA = tf_a;
  in.m_transformB = tf_b;
  btPointCollector out;
  gjk.getClosestPoints(in, out, nullptr);
  if (!out.m_hasResult) return false;
  *d = out.m_distance;
  return true;
}

}  // namespace

struct HullClearance::Impl {
  Impl(const World& w, const VehicleParams& p) : world(&w), index(w), hull(MakeHullParts(p)) {
    for (const Obstacle& o : w.obstacles) {
      btTransform tf;
      shapes.push_back(MakeObstacleShape(o, &tf));
      tf_W.push_back(tf);
    }
    // The farthest hull point from the centre of mass: a body corner or a rotor disc's rim.
    const double body = 0.5 * std::sqrt(2 * p.body_size_xy * p.body_size_xy + p.body_height * p.body_height);
    const double disc = std::hypot(p.arm_length + p.rotor_radius, std::fabs(p.rotor_z) + 0.5 * p.rotor_height);
    bounding_radius = std::max(body, disc);
    part_radius = {body, disc, disc, disc, disc};
    for (const HullPart& h : hull)
      centre_B.emplace_back(h.tf_B.getOrigin().x(), h.tf_B.getOrigin().y(), h.tf_B.getOrigin().z());
  }
  const World* world;
  WorldIndex index;
  std::vector<HullPart> hull;
  std::vector<std::unique_ptr<btConvexShape>> shapes;  ///< one per obstacle, in the world's order
  std::vector<btTransform> tf_W;
  double bounding_radius = 0;
  std::vector<double> part_radius;          ///< each part's reach from its centre, in hull order
  std::vector<Eigen::Vector3d> centre_B;    ///< each part's centre in the body frame
};

HullClearance::HullClearance(const World& world, const VehicleParams& params)
    : impl_(std::make_unique<Impl>(world, params)) {}
HullClearance::~HullClearance() = default;

double HullClearance::BoundingRadius() const { return impl_->bounding_radius; }

double HullClearance::ToObstacles(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB, double cutoff,
                                  int* which) const {
  const Impl& im = *impl_;
  const double R = im.bounding_radius;
  if (which) *which = -1;
  // Every hull point is within R of the centre, and the centre is inside the hull: obstacle
  // i's hull distance lies in [d_i - R, d_i] (d_i: its distance from the centre). Likewise
  // for each part about its own centre. What cannot beat the best so far (or the cutoff) is
  // bounded, not measured.
  const double d_centre = im.index.NearestDistance(p_W);
  if (!std::isfinite(d_centre)) return kInf;
  if (d_centre - R >= cutoff) return d_centre - R;
  const btTransform T_WB = Pose(p_W, q_WB);
  const Eigen::Matrix3d R_WB = q_WB.normalized().toRotationMatrix();
  double best = kInf, bound = kInf;
  std::vector<std::pair<double, size_t>> parts(im.hull.size());
  for (size_t i = 0; i < im.shapes.size(); ++i) {
    const Obstacle& o = im.world->obstacles[i];
    if (o.SignedDistance(p_W) - R > d_centre) continue;  // cannot be the nearest
    for (size_t j = 0; j < parts.size(); ++j)
      parts[j] = {o.SignedDistance(p_W + R_WB * im.centre_B[j]) - im.part_radius[j], j};
    std::sort(parts.begin(), parts.end());
    for (const auto& [lower, j] : parts) {
      if (lower >= std::min(best, cutoff)) {
        bound = std::min(bound, lower);
        continue;
      }
      double d = lower;  // GJK without an answer: the bound
      PairDistance(im.hull[j].shape.get(), T_WB * im.hull[j].tf_B, im.shapes[i].get(), im.tf_W[i], &d);
      if (d < best) {
        best = d;
        if (which) *which = static_cast<int>(i);
      }
    }
  }
  if (best < cutoff) return best;
  if (which) *which = -1;
  return std::min(best, bound);
}

double HullClearance::ToGround(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB) const {
  // The lowest point of each part is its support point straight down (margin included, as
  // Bullet's plane contact takes it).
  const btTransform T_WB = Pose(p_W, q_WB);
  double low = kInf;
  for (const HullPart& part : impl_->hull) {
    const btTransform T = T_WB * part.tf_B;
    const btVector3 down_local = T.getBasis().transpose() * btVector3(0, 0, -1);
    low = std::min<double>(low, (T * part.shape->localGetSupportingVertex(down_local)).z());
  }
  return low;
}

}  // namespace skystop
