// The hull clearance (engine/hull_clearance.h) against independent computations: a wall and
// a ceiling at known distances with the vehicle yawed 0 and 45 degrees (a rotor disc's rim,
// placed by hand from the X layout), the ground's lowest hull point from the body's corners
// and the discs' rims in closed form, every obstacle type against the minimum of its exact
// point distance over a dense sampling of the hull's surface at random attitudes, and the
// physics itself: the contact Bullet reports sets in where the clearance says it does.
#include "engine/hull_clearance.h"
#include "engine/physics.h"
#include "safety/random.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace skystop {
namespace {

constexpr double kDeg = M_PI / 180.0;

Obstacle Box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw, const std::string& name = "box") {
  Obstacle o;
  o.type = Obstacle::Type::kBox;
  o.origin_W = c;
  o.size = size;
  o.yaw = yaw;
  o.name = name;
  return o;
}
Obstacle Cylinder(const Eigen::Vector3d& base, double r, double h) {
  Obstacle o;
  o.type = Obstacle::Type::kCylinder;
  o.origin_W = base;
  o.radius = r;
  o.height = h;
  o.name = "cylinder";
  return o;
}
Obstacle Sphere(const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.type = Obstacle::Type::kSphere;
  o.origin_W = c;
  o.radius = r;
  o.name = "sphere";
  return o;
}

World WorldWith(std::vector<Obstacle> obstacles) {
  World w = testing::OpenWorld();
  w.obstacles = std::move(obstacles);
  return w;
}

Eigen::Quaterniond Attitude(double roll, double pitch, double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
}

// A wall whose face is the plane x = 1 (a thick box beyond it): at yaw 0 the X's nearest
// points are the rims of the two front discs, arm cos 45 + rotor radius ahead of the
// centre; at yaw 45 one disc's rim, arm + rotor radius ahead (a rotor tip towards the wall).
TEST(HullClearance, AWallAtAKnownDistanceYawedZeroAndFortyFiveDegrees) {
  const VehicleParams v = testing::ShippedVehicle();
  const World w = WorldWith({Box({1.5, 0, 2.5}, {1.0, 20.0, 5.0}, 0.0, "wall")});
  const HullClearance hull(w, v);
  const double reach0 = v.arm_length * std::cos(45 * kDeg) + v.rotor_radius;  // 0.1271 m
  const double reach45 = v.arm_length + v.rotor_radius;                        // 0.1535 m
  for (double x : {0.5, 0.8, 0.84}) {
    const Eigen::Vector3d p(x, 0.3, 1.5);
    int which = -2;
    EXPECT_NEAR(hull.ToObstacles(p, Attitude(0, 0, 0), INFINITY, &which), 1.0 - x - reach0, 1e-6) << x;
    EXPECT_EQ(which, 0);
    EXPECT_NEAR(hull.ToObstacles(p, Attitude(0, 0, 90 * kDeg)), 1.0 - x - reach0, 1e-6) << x;
    EXPECT_NEAR(hull.ToObstacles(p, Attitude(0, 0, 45 * kDeg)), 1.0 - x - reach45, 1e-6) << x;
    EXPECT_NEAR(hull.ToObstacles(p, Attitude(0, 0, -45 * kDeg)), 1.0 - x - reach45, 1e-6) << x;
  }
  // Overlapping by 4 mm: minus the depth.
  EXPECT_NEAR(hull.ToObstacles({1.0 - reach45 + 0.004, 0, 1.5}, Attitude(0, 0, 45 * kDeg)), -0.004, 1e-5);
  // A disc of the vehicle's radius (centre distance minus 0.1535 m) is exact only at 45
  // degrees: at yaw 0 it understates the clearance by 26 mm.
  EXPECT_GT(hull.ToObstacles({0.5, 0, 1.5}, Attitude(0, 0, 0)) - (0.5 - v.Radius()), 0.02);
}

// A ceiling (its underside z = 2) above a level vehicle: the rotor discs' tops, rotor_z + half
// the disc's thickness above the centre, whatever the yaw.
TEST(HullClearance, ACeilingAboveALevelVehicleMeetsTheDiscTops) {
  const VehicleParams v = testing::ShippedVehicle();
  const World w = WorldWith({Box({0, 0, 2.25}, {6, 6, 0.5}, 0.0)});
  const HullClearance hull(w, v);
  const double top = v.rotor_z + 0.5 * v.rotor_height;
  for (double yaw : {0.0, 45.0, 17.0})
    EXPECT_NEAR(hull.ToObstacles({0.2, -0.1, 1.7}, Attitude(0, 0, yaw * kDeg)), 2.0 - 1.7 - top, 1e-6) << yaw;
}

// The lowest hull point, computed independently: the body box's eight corners, and each
// disc's lowest rim point (centre height minus half the thickness times |n_z| minus the
// radius times the horizontal part of the axis n). Bullet rounds a disc's rim by its margin
// m (a disc of radius r - m and half thickness h - m, swept by a ball of radius m), and
// meets the ground with the box's sharp corners.
double LowestPoint(const VehicleParams& v, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  constexpr double m = 0.002;  // physics.cpp's margin
  const Eigen::Matrix3d R = q.toRotationMatrix();
  double low = INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c(0.5 * v.body_size_xy * (k & 1 ? 1 : -1), 0.5 * v.body_size_xy * (k & 2 ? 1 : -1),
                            0.5 * v.body_height * (k & 4 ? 1 : -1));
    low = std::min(low, (p + R * c).z());
  }
  const Eigen::Vector3d n = R.col(2);
  for (int i = 0; i < 4; ++i) {
    const double cz = (p + R * v.RotorPosition(i)).z();
    low = std::min(low, cz - (0.5 * v.rotor_height - m) * std::fabs(n.z()) -
                            (v.rotor_radius - m) * std::sqrt(std::max(0.0, 1.0 - n.z() * n.z())) - m);
  }
  return low;
}

TEST(HullClearance, TheGroundMeetsTheLowestCornerOrRimAtAnyAttitude) {
  const VehicleParams v = testing::ShippedVehicle();
  const World w = WorldWith({});
  const HullClearance hull(w, v);
  EXPECT_NEAR(hull.ToGround({0, 0, 0.4}, Attitude(0, 0, 0.3)), 0.4 - 0.5 * v.body_height, 1e-9);
  EXPECT_EQ(hull.ToObstacles({0, 0, 0.4}, Attitude(0, 0, 0)), INFINITY) << "no obstacles: the ground is excluded";
  Rng rng(11);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = Attitude(rng.Uniform(-0.7, 0.7), rng.Uniform(-0.7, 0.7), rng.Uniform(-M_PI, M_PI));
    const Eigen::Vector3d p(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0.1, 2));
    EXPECT_NEAR(hull.ToGround(p, q), LowestPoint(v, p, q), 1e-9) << k;
  }
}

/// Points on the hull's surface (body frame), about `step` apart: the body box's faces and
/// each rotor disc's faces and rim.
std::vector<Eigen::Vector3d> HullSurface(const VehicleParams& v, double step) {
  std::vector<Eigen::Vector3d> pts;
  const auto n_of = [&](double len) { return std::max(1, static_cast<int>(std::ceil(len / step))); };
  const Eigen::Vector3d half(0.5 * v.body_size_xy, 0.5 * v.body_size_xy, 0.5 * v.body_height);
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = n_of(2 * half[a]), nb = n_of(2 * half[b]);
    for (double s : {-1.0, 1.0})
      for (int i = 0; i <= na; ++i)
        for (int j = 0; j <= nb; ++j) {
          Eigen::Vector3d x;
          x[axis] = s * half[axis];
          x[a] = -half[a] + 2 * half[a] * i / na;
          x[b] = -half[b] + 2 * half[b] * j / nb;
          pts.push_back(x);
        }
  }
  const double r = v.rotor_radius, h = 0.5 * v.rotor_height;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d c = v.RotorPosition(k);
    const int nr = n_of(r), nh = n_of(2 * h);
    for (int i = 0; i <= nr; ++i) {
      const double rho = r * i / nr;
      const int nt = std::max(1, n_of(2 * M_PI * rho));
      for (int j = 0; j < nt; ++j) {
        const double t = 2 * M_PI * j / nt;
        const Eigen::Vector3d e(rho * std::cos(t), rho * std::sin(t), 0);
        pts.push_back(c + e + Eigen::Vector3d(0, 0, h));
        pts.push_back(c + e - Eigen::Vector3d(0, 0, h));
        if (i == nr)
          for (int m = 1; m < nh; ++m) pts.push_back(c + e + Eigen::Vector3d(0, 0, -h + 2 * h * m / nh));
      }
    }
  }
  return pts;
}

// Every obstacle type at random attitudes of the vehicle: the clearance equals the least
// exact point distance over the hull's sampled surface, within the sampling step and the
// 2 mm rounding Bullet gives the shapes' edges (its margin).
TEST(HullClearance, MatchesTheSampledHullSurfaceForEveryObstacleTypeAndAttitude) {
  const VehicleParams v = testing::ShippedVehicle();
  const std::vector<Eigen::Vector3d> surface = HullSurface(v, 0.0015);
  Rng rng(2024);
  int checked = 0;
  for (int k = 0; k < 120; ++k) {
    const Eigen::Vector3d p(0, 0, 2);
    const Eigen::Quaterniond q = Attitude(rng.Uniform(-0.6, 0.6), rng.Uniform(-0.6, 0.6), rng.Uniform(-M_PI, M_PI));
    const Eigen::Vector3d dir = Eigen::Vector3d(rng.Normal(), rng.Normal(), 0.5 * rng.Normal()).normalized();
    const double size = rng.Uniform(0.02, 0.4), gap = rng.Uniform(0.0, 0.25);
    Obstacle o;
    switch (k % 3) {
      case 0: o = Box(p + dir * (size + 0.16 + gap), Eigen::Vector3d(2 * size, 1.5 * size, 3 * size), rng.Uniform(-M_PI, M_PI)); break;
      case 1: o = Cylinder(p + dir * (size + 0.16 + gap) - Eigen::Vector3d(0, 0, 0.5), size, 1.0); break;
      default: o = Sphere(p + dir * (size + 0.16 + gap), size); break;
    }
    const World w = WorldWith({o});
    const HullClearance hull(w, v);
    const Eigen::Matrix3d R = q.toRotationMatrix();
    double sampled = INFINITY;
    for (const Eigen::Vector3d& x : surface) sampled = std::min(sampled, o.SignedDistance(p + R * x));
    if (sampled < 0.004) continue;  // overlapping or nearly: the sampled minimum is not the distance
    ++checked;
    EXPECT_NEAR(hull.ToObstacles(p, q), sampled, 0.003) << "case " << k << " type " << k % 3;
  }
  EXPECT_GT(checked, 80);
}

// The cutoff: far from it the answer is only a bound at least the cutoff; below it, exact.
TEST(HullClearance, ACutoffSkipsOnlyWhatCannotBeBelowIt) {
  const VehicleParams v = testing::ShippedVehicle();
  const World w = WorldWith({Box({1.5, 0, 2.5}, {1.0, 20.0, 5.0}, 0.0), Sphere({-3, 0, 1.5}, 0.2)});
  const HullClearance hull(w, v);
  const Eigen::Quaterniond q = Attitude(0, 0, 0);
  const double exact = hull.ToObstacles({0.2, 0, 1.5}, q);
  EXPECT_NEAR(exact, 0.8 - (v.arm_length * std::cos(45 * kDeg) + v.rotor_radius), 1e-6);
  EXPECT_EQ(hull.ToObstacles({0.2, 0, 1.5}, q, exact + 1e-3), exact);
  int which = 7;
  const double bound = hull.ToObstacles({0.2, 0, 1.5}, q, 0.3, &which);
  EXPECT_GE(bound, 0.3);
  EXPECT_LE(bound, exact);
  EXPECT_EQ(which, -1);
  EXPECT_GE(hull.BoundingRadius(), v.Radius());
}

// The physics agrees: Bullet reports a contact once the clearance is below 0 (half a
// millimetre into the wall) and none at 6 mm, with a rotor tip or two rims towards the wall.
TEST(HullClearance, BulletsContactSetsInWhereTheClearanceSaysItDoes) {
  const VehicleParams v = testing::ShippedVehicle();
  const World w = WorldWith({Box({1.5, 0, 2.5}, {1.0, 20.0, 5.0}, 0.0, "wall")});
  const HullClearance hull(w, v);
  for (double yaw : {0.0, 45.0 * kDeg, 30.0 * kDeg}) {
    for (double gap : {-0.0005, 0.006}) {
      // The centre where the clearance is `gap`, found by bisection on the clearance alone.
      const Eigen::Quaterniond q = Attitude(0, 0, yaw);
      double lo = 0.5, hi = 0.95;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (hull.ToObstacles({mid, 0, 1.5}, q) > gap ? lo : hi) = mid;
      }
      Physics physics(w, v);
      RotorState rotors;
      physics.Reset({lo, 0, 1.5}, yaw, &rotors);
      physics.SetRotorForcesEnabled(false);
      physics.Step(rotors, v.Dt());
      const Contact c = physics.FirstContact();
      EXPECT_EQ(c.touching, gap < 0) << "yaw " << yaw / kDeg << " gap " << gap;
      if (c.touching) {
        EXPECT_EQ(c.object, "wall");
      }
    }
  }
}

}  // namespace
}  // namespace skystop
