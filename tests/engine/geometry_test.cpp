// Ground-truth geometry: signed distances to each obstacle type against hand-computed
// values, and the world index's nearest-distance and raycast queries against brute force
// (over the obstacles, and, for the raycast, an independent sphere-tracing march).
#include "safety/random.h"
#include "engine/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace skystop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;

Obstacle Cylinder(const Eigen::Vector3d& base, double r, double h) {
  Obstacle o;
  o.type = Obstacle::Type::kCylinder;
  o.origin_W = base;
  o.radius = r;
  o.height = h;
  return o;
}
Obstacle Box(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw) {
  Obstacle o;
  o.type = Obstacle::Type::kBox;
  o.origin_W = c;
  o.size = size;
  o.yaw = yaw;
  return o;
}
Obstacle Sphere(const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.type = Obstacle::Type::kSphere;
  o.origin_W = c;
  o.radius = r;
  return o;
}

// ---------------------------------------------------------------- hand-computed distances

TEST(SignedDistance, Cylinder) {
  const Obstacle c = Cylinder({1, 2, 0}, 0.5, 3.0);
  EXPECT_NEAR(c.SignedDistance({1 + 0.5 + 0.7, 2, 1.5}), 0.7, 1e-12);          // side
  EXPECT_NEAR(c.SignedDistance({1, 2 - 0.5 - 0.25, 0.1}), 0.25, 1e-12);        // side, low
  EXPECT_NEAR(c.SignedDistance({1, 2, 3.4}), 0.4, 1e-12);                      // above the axis
  EXPECT_NEAR(c.SignedDistance({1.3, 2.2, 3.4}), 0.4, 1e-12);                  // above the top disc
  EXPECT_NEAR(c.SignedDistance({1 + 0.5 + 0.3, 2, 3 + 0.4}), 0.5, 1e-12);      // diagonal to the rim
  const Eigen::Vector2d dir = Eigen::Vector2d(1, -1).normalized();  // rim at 45 degrees
  EXPECT_NEAR(c.SignedDistance({1 + 0.8 * dir.x(), 2 + 0.8 * dir.y(), -0.4}), 0.5, 1e-12);  // below the base rim
  EXPECT_NEAR(c.SignedDistance({1, 2, 1.5}), -0.5, 1e-12);                     // inside, on the axis
  EXPECT_NEAR(c.SignedDistance({1.4, 2, 1.5}), -0.1, 1e-12);                   // inside near the side
  EXPECT_NEAR(c.SignedDistance({1, 2, 2.9}), -0.1, 1e-12);                     // inside near the top
  EXPECT_NEAR(c.SignedDistance({1.5, 2, 1.0}), 0.0, 1e-12);                    // on the surface
}

TEST(SignedDistance, BoxYawedThirtyDegrees) {
  const Eigen::Vector3d c(0.5, -1.0, 1.0);
  const Obstacle b = Box(c, {2.0, 1.0, 0.6}, 30 * kDeg);
  const Eigen::Vector3d ex(std::cos(30 * kDeg), std::sin(30 * kDeg), 0);
  const Eigen::Vector3d ey(-std::sin(30 * kDeg), std::cos(30 * kDeg), 0);
  const Eigen::Vector3d ez(0, 0, 1);
  EXPECT_NEAR(b.SignedDistance(c + 1.3 * ex), 0.3, 1e-12);                         // +x face
  EXPECT_NEAR(b.SignedDistance(c - 0.9 * ey + 0.2 * ex), 0.4, 1e-12);              // -y face
  EXPECT_NEAR(b.SignedDistance(c + 0.5 * ez), 0.2, 1e-12);                         // top face
  EXPECT_NEAR(b.SignedDistance(c + 1.3 * ex + 0.9 * ey), 0.5, 1e-12);              // vertical edge
  EXPECT_NEAR(b.SignedDistance(c - 1.1 * ex + 0.7 * ey - 0.5 * ez), 0.3, 1e-12);   // corner
  EXPECT_NEAR(b.SignedDistance(c + 0.8 * ex), -0.2, 1e-12);                        // inside, near +x
  EXPECT_NEAR(b.SignedDistance(c), -0.3, 1e-12);                                   // centre: z half
  EXPECT_NEAR(b.SignedDistance(c + 0.45 * ey), -0.05, 1e-12);                      // inside, near +y
  // The same point unrotated would be inside: the yaw matters.
  const Eigen::Vector3d p = c + Eigen::Vector3d(0.95, 0.45, 0);
  EXPECT_GT(b.SignedDistance(p), 0.0);
  EXPECT_LT(Box(c, {2.0, 1.0, 0.6}, 0.0).SignedDistance(p), 0.0);
}

TEST(SignedDistance, Sphere) {
  const Obstacle s = Sphere({3, -1, 2}, 0.5);
  const Eigen::Vector3d d = Eigen::Vector3d(1, 2, -2).normalized();
  EXPECT_NEAR(s.SignedDistance(Eigen::Vector3d(3, -1, 2) + 1.2 * d), 0.7, 1e-12);
  EXPECT_NEAR(s.SignedDistance({3, -1, 2}), -0.5, 1e-12);
  EXPECT_NEAR(s.SignedDistance(Eigen::Vector3d(3, -1, 2) + 0.3 * d), -0.2, 1e-12);
}

// ---------------------------------------------------------------- random worlds

World RandomWorld(uint64_t seed) {
  Rng rng(seed);
  World w;
  w.name = "random";
  w.bounds_min = Eigen::Vector3d(-15, -10, 0);
  w.bounds_max = Eigen::Vector3d(15, 10, 8);
  const int n = 30 + static_cast<int>(rng.Uniform() * 30);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(rng.Uniform(-15, 15), rng.Uniform(-10, 10), rng.Uniform(0, 6));
    Obstacle o;
    switch (i % 3) {
      case 0: o = Cylinder({c.x(), c.y(), rng.Uniform(0, 2)}, rng.Uniform(0.1, 1.0), rng.Uniform(0.5, 8)); break;
      case 1:
        o = Box(c, {rng.Uniform(0.2, 4), rng.Uniform(0.2, 4), rng.Uniform(0.2, 3)},
                rng.Uniform(-M_PI, M_PI));
        break;
      default: o = Sphere(c, rng.Uniform(0.1, 1.5)); break;
    }
    o.name = "o#" + std::to_string(i);
    w.obstacles.push_back(o);
  }
  return w;
}

Eigen::Vector3d RandomPoint(Rng& rng) {
  // The bounds plus a few metres around them (the pilots probe a little outside).
  return Eigen::Vector3d(rng.Uniform(-18, 18), rng.Uniform(-13, 13), rng.Uniform(-0.5, 10));
}

TEST(WorldIndex, NearestDistanceEqualsBruteForce) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const World w = RandomWorld(seed);
    for (const double cell : {1.0, 2.0, 3.5}) {
      const WorldIndex index(w, cell);
      Rng rng(MixSeed(seed, 99));
      for (int k = 0; k < 1500; ++k) {
        const Eigen::Vector3d p = RandomPoint(rng);
        double brute = kInf;
        int brute_i = -1;
        for (int i = 0; i < static_cast<int>(w.obstacles.size()); ++i) {
          const double d = w.obstacles[i].SignedDistance(p);
          if (d < brute) {
            brute = d;
            brute_i = i;
          }
        }
        int which = -2;
        const double got = index.NearestDistance(p, &which);
        ASSERT_NEAR(got, brute, 1e-12) << "seed " << seed << " cell " << cell << " p "
                                       << p.transpose();
        ASSERT_GE(which, 0);
        ASSERT_NEAR(w.obstacles[which].SignedDistance(p), brute, 1e-12);
        (void)brute_i;
      }
    }
  }
}

TEST(WorldIndex, NearestDistanceIsInfiniteWithoutObstacles) {
  World w;
  w.bounds_min = Eigen::Vector3d(-5, -5, 0);
  w.bounds_max = Eigen::Vector3d(5, 5, 5);
  const WorldIndex index(w);
  EXPECT_EQ(index.NearestDistance({0, 0, 1}), kInf);
}

// First hit by brute force over every obstacle and the ground, with Obstacle::Raycast.
bool BruteRaycast(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  double t_max, double* t) {
  double best = kInf;
  if (d.z() < 0) {
    const double tg = -o.z() / d.z();
    if (tg >= 0 && tg <= t_max) best = tg;
  }
  for (const Obstacle& ob : w.obstacles) {
    double th;
    if (ob.Raycast(o, d, t_max, &th)) best = std::min(best, th);
  }
  if (best <= t_max) {
    *t = best;
    return true;
  }
  return false;
}

// Independent of Obstacle::Raycast: sphere tracing on the exact signed distances (obstacles
// and the ground). Returns false on a miss; *ambiguous when the ray grazes a surface.
bool MarchRay(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
              double* t, bool* ambiguous) {
  *ambiguous = false;
  double s = 0.0;
  for (int it = 0; it < 20000; ++it) {
    const Eigen::Vector3d p = o + s * d;
    double sd = p.z();
    for (const Obstacle& ob : w.obstacles) sd = std::min(sd, ob.SignedDistance(p));
    if (sd <= 1e-9) {
      *t = s;
      return true;
    }
    s += sd;
    if (s > t_max) return false;
  }
  *ambiguous = true;
  return false;
}

TEST(WorldIndex, RaycastEqualsBruteForceOverObstaclesAndGround) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const World w = RandomWorld(seed);
    const WorldIndex index(w, 2.0);
    Rng rng(MixSeed(seed, 7));
    int hits = 0, ground_hits = 0;
    for (int k = 0; k < 1500; ++k) {
      const Eigen::Vector3d o(rng.Uniform(-15, 15), rng.Uniform(-10, 10), rng.Uniform(0.05, 8));
      Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
      if (k % 10 == 0) d.z() = 0;  // horizontal rays: the DDA's common case
      if (k % 37 == 0) d = Eigen::Vector3d(0, 0, k % 2 ? 1 : -1);  // straight up / down
      d.normalize();
      const double t_max = rng.Uniform(1, 25);
      double t_idx = -1, t_bf = -1;
      const bool h_idx = index.Raycast(o, d, t_max, &t_idx);
      const bool h_bf = BruteRaycast(w, o, d, t_max, &t_bf);
      ASSERT_EQ(h_idx, h_bf) << "seed " << seed << " ray " << k << " o " << o.transpose()
                             << " d " << d.transpose();
      if (h_bf) {
        ASSERT_NEAR(t_idx, t_bf, 1e-9);
        ++hits;
        const Eigen::Vector3d p = o + t_bf * d;
        if (std::fabs(p.z()) < 1e-9) ++ground_hits;
      }
    }
    EXPECT_GT(hits, 100);
    EXPECT_GT(ground_hits, 10);
  }
}

TEST(ObstacleRaycast, AgreesWithSphereTracingTheSignedDistance) {
  int compared = 0;
  for (uint64_t seed = 11; seed <= 16; ++seed) {
    const World w = RandomWorld(seed);
    Rng rng(MixSeed(seed, 3));
    for (int k = 0; k < 800; ++k) {
      const Eigen::Vector3d o(rng.Uniform(-15, 15), rng.Uniform(-10, 10), rng.Uniform(0.05, 8));
      double sd0 = o.z();
      for (const Obstacle& ob : w.obstacles) sd0 = std::min(sd0, ob.SignedDistance(o));
      if (sd0 < 1e-3) continue;  // start in free space
      Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
      d.normalize();
      const double t_max = 20;
      double t_bf = -1, t_m = -1;
      bool ambiguous;
      const bool h_bf = BruteRaycast(w, o, d, t_max, &t_bf);
      const bool h_m = MarchRay(w, o, d, t_max, &t_m, &ambiguous);
      if (ambiguous) continue;
      ++compared;
      ASSERT_EQ(h_bf, h_m) << "seed " << seed << " ray " << k << " o " << o.transpose() << " d "
                           << d.transpose() << " t_bf " << t_bf << " t_march " << t_m;
      if (h_bf) {
        ASSERT_NEAR(t_bf, t_m, 1e-5);
      }
    }
  }
  EXPECT_GT(compared, 3000);
}

TEST(ObstacleRaycast, FromInsideHitsAtZero) {
  for (const Obstacle& o : {Cylinder({0, 0, 0}, 0.5, 2), Box({0, 0, 1}, {1, 1, 1}, 0.3),
                            Sphere({0, 0, 1}, 0.5)}) {
    double t = -1;
    ASSERT_TRUE(o.Raycast({0.1, 0.0, 1.0}, Eigen::Vector3d(1, 0, 0), 5.0, &t));
    EXPECT_EQ(t, 0.0);
  }
}

}  // namespace
}  // namespace skystop
