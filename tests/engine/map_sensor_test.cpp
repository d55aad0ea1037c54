// The simulated range sensor and the observed map built from it: a hand-made scan gives
// free space along each ray, an occupied cell at each hit and unknown behind it; queries
// equal brute force over the occupied centres; the OctoMap of record (lazy or eager) agrees
// with the cell cache. With no noise and no dropouts every sensor return lies on a true
// surface and every direction is covered.
#include "engine/observed_map.h"
#include "safety/random.h"
#include "engine/sensor.h"
#include "engine/world.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <cmath>
#include <set>
#include <tuple>

namespace skystop {
namespace {

using safety::Occupancy;
constexpr double kRes = 0.1;

Eigen::Vector3d Centre(int x, int y, int z) {
  return Eigen::Vector3d((x + 0.5) * kRes, (y + 0.5) * kRes, (z + 0.5) * kRes);
}
Eigen::Vector3i CellOf(const Eigen::Vector3d& p) {
  return Eigen::Vector3i(int(std::floor(p.x() / kRes)), int(std::floor(p.y() / kRes)),
                         int(std::floor(p.z() / kRes)));
}

const char* Name(Occupancy o) {
  return o == Occupancy::kFree ? "free" : (o == Occupancy::kOccupied ? "occupied" : "unknown");
}

// ---------------------------------------------------------------- a hand-made scan

struct HandScene {
  Eigen::Vector3d origin = Centre(0, 0, 10);  // (0.05, 0.05, 1.05)
  Eigen::Vector3d hit_x = Centre(20, 0, 10);  // 2 m along +x
  Eigen::Vector3d hit_y = Centre(0, 15, 10);  // 1.5 m along +y
  Eigen::Vector3d hit_d{-1.23, -0.71, 1.37};  // off-axis
  Eigen::Vector3d miss_up = Centre(0, 0, 40); // 3 m up, no return (max range)
  Scan scan;
  HandScene() {
    scan.origin_W = origin;
    scan.returns = {{hit_x.cast<float>(), true},
                    {hit_y.cast<float>(), true},
                    {hit_d.cast<float>(), true},
                    {miss_up.cast<float>(), false}};
  }
  std::vector<Eigen::Vector3d> OccupiedCentres() const {
    std::vector<Eigen::Vector3d> c;
    for (const Eigen::Vector3d& h : {hit_x, hit_y, hit_d}) {
      const Eigen::Vector3i k = CellOf(h);
      c.push_back(Centre(k.x(), k.y(), k.z()));
    }
    return c;
  }
};

ObservedMap MakeMap(bool eager = false, double carve = 1e9) {
  return ObservedMap(kRes, Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 5), eager, carve);
}

TEST(ObservedMap, AlongTheRayFreeAtTheHitOccupiedBehindUnknown) {
  const HandScene s;
  ObservedMap map = MakeMap();
  const MapUpdateStats st = map.Insert(s.scan);
  EXPECT_EQ(st.rays, 4);
  EXPECT_EQ(st.new_occupied, 3);
  // +x ray: cells 0..19 free, 20 occupied, beyond unknown.
  for (int x = 0; x < 20; ++x) EXPECT_EQ(map.OccupancyAt(Centre(x, 0, 10)), Occupancy::kFree) << x;
  EXPECT_EQ(map.OccupancyAt(Centre(20, 0, 10)), Occupancy::kOccupied);
  for (int x = 21; x < 35; ++x) EXPECT_EQ(map.OccupancyAt(Centre(x, 0, 10)), Occupancy::kUnknown) << x;
  // +y ray.
  for (int y = 1; y < 15; ++y) EXPECT_EQ(map.OccupancyAt(Centre(0, y, 10)), Occupancy::kFree) << y;
  EXPECT_EQ(map.OccupancyAt(Centre(0, 15, 10)), Occupancy::kOccupied);
  for (int y = 16; y < 25; ++y) EXPECT_EQ(map.OccupancyAt(Centre(0, y, 10)), Occupancy::kUnknown) << y;
  // Straight up without a return: free all the way to the end point, unknown past it.
  for (int z = 11; z <= 40; ++z) EXPECT_EQ(map.OccupancyAt(Centre(0, 0, z)), Occupancy::kFree) << z;
  for (int z = 41; z < 48; ++z) EXPECT_EQ(map.OccupancyAt(Centre(0, 0, z)), Occupancy::kUnknown) << z;
  // Off-axis ray: every sample strictly before the hit cell is free, the hit occupied, past
  // it unknown.
  const Eigen::Vector3d d = (s.hit_d - s.origin).normalized();
  const double len = (s.hit_d - s.origin).norm();
  const Eigen::Vector3i hit_cell = CellOf(s.hit_d);
  for (double a = 0.0; a < len; a += 0.01) {
    const Eigen::Vector3d p = s.origin + a * d;
    if (CellOf(p) == hit_cell) continue;
    ASSERT_EQ(map.OccupancyAt(p), Occupancy::kFree) << "at " << a << " m along the ray";
  }
  EXPECT_EQ(map.OccupancyAt(s.hit_d), Occupancy::kOccupied);
  for (double a = len + 0.15; a < len + 1.0; a += 0.05)
    EXPECT_EQ(map.OccupancyAt(s.origin + a * d), Occupancy::kUnknown) << a;
  // Off every ray: unknown.
  EXPECT_EQ(map.OccupancyAt(Centre(10, 10, 10)), Occupancy::kUnknown);
  EXPECT_EQ(map.OccupancyAt(Centre(-7, 5, 20)), Occupancy::kUnknown);
  // The occupied centres are exactly the three hit cells.
  std::set<std::tuple<int, int, int>> got, want;
  for (const Eigen::Vector3f& c : map.OccupiedCentres()) {
    const Eigen::Vector3i k = CellOf(c.cast<double>());
    got.insert({k.x(), k.y(), k.z()});
  }
  for (const Eigen::Vector3d& c : s.OccupiedCentres()) {
    const Eigen::Vector3i k = CellOf(c);
    want.insert({k.x(), k.y(), k.z()});
  }
  EXPECT_EQ(got, want);
  EXPECT_EQ(map.OccupiedCentres().size(), 3u);
}

TEST(ObservedMap, ClearanceAndOccupiedWithinEqualBruteForceOverCentres) {
  const HandScene s;
  ObservedMap map = MakeMap();
  map.Insert(s.scan);
  const std::vector<Eigen::Vector3d> centres = s.OccupiedCentres();
  Rng rng(5);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(rng.Uniform(-3, 4), rng.Uniform(-3, 4), rng.Uniform(0, 4));
    double brute = 1e9;
    for (const auto& c : centres) brute = std::min(brute, (c - p).norm());
    EXPECT_NEAR(map.Clearance(p, 50.0), brute, 1e-5);
    EXPECT_NEAR(map.Clearance(p, 0.5 * brute), 0.5 * brute, 1e-9) << "capped at max_distance";
    if (k % 100 == 0) {  // a cap or radius far beyond the region: the whole region, no overflow
      EXPECT_NEAR(map.Clearance(p, 1e12), brute, 1e-5);
      std::vector<Eigen::Vector3d> all;
      map.OccupiedWithin(p, 1e12, &all);
      EXPECT_EQ(all.size(), centres.size());
    }
    const double radius = rng.Uniform(0.1, 3.0);
    std::vector<Eigen::Vector3d> out;
    map.OccupiedWithin(p, radius, &out);
    size_t want = 0;
    bool borderline = false;
    for (const auto& c : centres) {
      const double dist = (c - p).norm();
      if (std::fabs(dist - radius) < 1e-4) borderline = true;
      if (dist <= radius) {
        ++want;
        bool found = false;
        for (const auto& q : out) found = found || (q - c).norm() < 1e-5;
        if (!borderline) {
          EXPECT_TRUE(found) << "missing centre " << c.transpose();
        }
      }
    }
    if (!borderline) {
      EXPECT_EQ(out.size(), want);
    }
    for (const auto& q : out) EXPECT_LE((q - p).norm(), radius + 1e-4);
  }
}

TEST(ObservedMap, FreeSpaceIsCarvedOnlyUpToTheCarveRange) {
  const HandScene s;
  ObservedMap map = MakeMap(false, 1.0);
  map.Insert(s.scan);
  // +x: free within 1 m of the origin, unknown past it, the hit still recorded at 2 m.
  for (int x = 0; x <= 9; ++x) EXPECT_EQ(map.OccupancyAt(Centre(x, 0, 10)), Occupancy::kFree) << x;
  for (int x = 12; x < 20; ++x) EXPECT_EQ(map.OccupancyAt(Centre(x, 0, 10)), Occupancy::kUnknown) << x;
  EXPECT_EQ(map.OccupancyAt(Centre(20, 0, 10)), Occupancy::kOccupied);
  // Up, no return: free for 1 m, then unknown.
  for (int z = 11; z <= 19; ++z) EXPECT_EQ(map.OccupancyAt(Centre(0, 0, z)), Occupancy::kFree) << z;
  for (int z = 22; z <= 40; ++z) EXPECT_EQ(map.OccupancyAt(Centre(0, 0, z)), Occupancy::kUnknown) << z;
  EXPECT_EQ(map.OccupiedCentres().size(), 3u);
}

TEST(ObservedMap, CellsOutsideTheRegionReadUnknown) {
  ObservedMap map(kRes, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2));
  Scan scan;
  scan.origin_W = Eigen::Vector3d(1.05, 1.05, 1.05);
  scan.returns = {{Eigen::Vector3f(9.05f, 1.05f, 1.05f), false}};
  map.Insert(scan);
  EXPECT_EQ(map.OccupancyAt({2.55, 1.05, 1.05}), Occupancy::kFree);  // inside the 1 m margin
  EXPECT_EQ(map.OccupancyAt({4.05, 1.05, 1.05}), Occupancy::kUnknown);
}

// Every known cell of the cache agrees with the OcTree; unknown cells have no node.
void ExpectTreeAgrees(const ObservedMap& map, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi,
                      const char* what) {
  const octomap::OcTree& tree = map.Tree();
  long known = 0;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const Eigen::Vector3d c = Centre(x, y, z);
        const Occupancy o = map.OccupancyAt(c);
        const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
        if (o == Occupancy::kUnknown) {
          ASSERT_EQ(n, nullptr) << what << ": unknown cell " << x << "," << y << "," << z
                                << " has a tree node";
          continue;
        }
        ++known;
        ASSERT_NE(n, nullptr) << what << ": " << Name(o) << " cell " << x << "," << y << "," << z
                              << " is missing from the tree";
        ASSERT_EQ(tree.isNodeOccupied(n), o == Occupancy::kOccupied)
            << what << ": cell " << x << "," << y << "," << z << " is " << Name(o)
            << " in the cache";
      }
  EXPECT_GT(known, 0) << what;
}

TEST(ObservedMap, LazyAndEagerOctreesAgreeWithTheCellCache) {
  const HandScene s;
  ObservedMap lazy = MakeMap(false), eager = MakeMap(true);
  lazy.Insert(s.scan);
  eager.Insert(s.scan);
  const Eigen::Vector3i lo(-20, -20, 0), hi(25, 20, 48);
  ExpectTreeAgrees(lazy, lo, hi, "lazy");
  ExpectTreeAgrees(eager, lo, hi, "eager");
  // A second scan after the tree was built: the lazy tree must catch up.
  Scan more;
  more.origin_W = Centre(5, 5, 10);
  more.returns = {{Centre(5, -8, 10).cast<float>(), true}, {Centre(14, 5, 12).cast<float>(), false}};
  lazy.Insert(more);
  eager.Insert(more);
  ExpectTreeAgrees(lazy, lo, hi, "lazy after a second scan");
  ExpectTreeAgrees(eager, lo, hi, "eager after a second scan");
}

TEST(ObservedMap, WrittenOctoMapFileReadsBackWithTheSameCells) {
  const HandScene s;
  ObservedMap map = MakeMap(false);
  map.Insert(s.scan);
  char tmpl[] = "/tmp/skystop_bt_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string file = std::string(tmpl) + "/map.bt";
  ASSERT_TRUE(map.WriteTree(file));
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(file));
  const Eigen::Vector3i lo(-20, -20, 0), hi(25, 20, 48);
  long checked = 0;
  for (int x = lo.x(); x <= hi.x(); ++x)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const Eigen::Vector3d c = Centre(x, y, z);
        const Occupancy o = map.OccupancyAt(c);
        const octomap::OcTreeNode* n = back.search(c.x(), c.y(), c.z());
        if (o == Occupancy::kUnknown) {
          ASSERT_EQ(n, nullptr);
          continue;
        }
        ASSERT_NE(n, nullptr);
        ASSERT_EQ(back.isNodeOccupied(n), o == Occupancy::kOccupied);
        ++checked;
      }
  EXPECT_GT(checked, 0);
  std::remove(file.c_str());
  rmdir(tmpl);
}

// ---------------------------------------------------------------- the sensor

// A closed room: walls and a ceiling as boxes, a pillar and a ball inside.
World Room() {
  World w;
  w.name = "room";
  w.bounds_min = Eigen::Vector3d(-6, -6, 0);
  w.bounds_max = Eigen::Vector3d(6, 6, 5);
  auto box = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw) {
    Obstacle o;
    o.type = Obstacle::Type::kBox;
    o.origin_W = c;
    o.size = size;
    o.yaw = yaw;
    o.name = "box#" + std::to_string(w.obstacles.size());
    w.obstacles.push_back(o);
  };
  box({0, 0, 4.15}, {12, 12, 0.3}, 0);     // ceiling, underside at z = 4
  box({5.15, 0, 2.1}, {0.3, 12, 4.3}, 0);
  box({-5.15, 0, 2.1}, {0.3, 12, 4.3}, 0);
  box({0, 5.15, 2.1}, {12, 0.3, 4.3}, 0);
  box({0, -5.15, 2.1}, {12, 0.3, 4.3}, 0);
  box({-2, 2.5, 0.8}, {1.0, 0.6, 1.6}, 0.5);
  Obstacle c;
  c.type = Obstacle::Type::kCylinder;
  c.origin_W = Eigen::Vector3d(2, 1, 0);
  c.radius = 0.3;
  c.height = 4;
  c.name = "cylinder";
  w.obstacles.push_back(c);
  Obstacle s;
  s.type = Obstacle::Type::kSphere;
  s.origin_W = Eigen::Vector3d(-1.5, -2, 2.5);
  s.radius = 0.6;
  s.name = "sphere";
  w.obstacles.push_back(s);
  return w;
}

SensorParams Exact() {
  SensorParams p;  // the header's defaults, then noise and dropouts off
  p.rays = 2000;
  p.range = 20.0;
  p.range_noise = 0.0;
  p.dropout = 0.0;
  return p;
}

TEST(RangeSensor, WithoutNoiseEveryHitLiesOnATrueSurface) {
  const World w = Room();
  const WorldIndex index(w);
  for (uint64_t seed = 0; seed < 5; ++seed) {
    RangeSensor sensor(Exact(), seed);
    Scan scan;
    const Eigen::Vector3d o(0.3 + 0.2 * seed, -0.2, 1.0 + 0.3 * seed);
    sensor.Take(index, o, &scan);
    EXPECT_EQ(scan.origin_W, o);
    // A closed room within range: every ray returns, and returns a hit.
    ASSERT_EQ(static_cast<int>(scan.returns.size()), 2000) << "seed " << seed;
    for (const Return& r : scan.returns) {
      ASSERT_TRUE(r.hit);
      const Eigen::Vector3d e = r.end_W.cast<double>();
      const double surface = std::min(std::fabs(index.NearestDistance(e)), std::fabs(e.z()));
      ASSERT_LT(surface, 1e-4) << "return at " << e.transpose() << " is off every surface";
    }
  }
}

TEST(RangeSensor, EveryDirectionIsCoveredUpAndDownIncluded) {
  const World w = Room();
  const WorldIndex index(w);
  RangeSensor sensor(Exact(), 3);
  Scan scan;
  const Eigen::Vector3d o(0.5, 0.5, 1.5);
  sensor.Take(index, o, &scan);
  ASSERT_FALSE(scan.returns.empty());
  std::vector<Eigen::Vector3d> dirs;
  for (const Return& r : scan.returns) dirs.push_back((r.end_W.cast<double>() - o).normalized());
  // Straight up reaches the ceiling's underside, straight down the floor.
  auto most = [&](double sign) {
    size_t best = 0;
    for (size_t i = 0; i < dirs.size(); ++i)
      if (sign * dirs[i].z() > sign * dirs[best].z()) best = i;
    return best;
  };
  const size_t up = most(1), down = most(-1);
  EXPECT_GT(dirs[up].z(), 0.99);
  EXPECT_LT(dirs[down].z(), -0.99);
  EXPECT_NEAR(scan.returns[up].end_W.z(), 4.0, 1e-3);
  EXPECT_NEAR(scan.returns[down].end_W.z(), 0.0, 1e-3);
  // Any direction has a ray within 6 degrees (2000 rays are about 4.5 degrees apart).
  Rng rng(17);
  const double cos_tol = std::cos(6.0 * M_PI / 180);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d q = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    double best = -1;
    for (const auto& d : dirs) best = std::max(best, d.dot(q));
    ASSERT_GT(best, cos_tol) << "no ray near direction " << q.transpose();
  }
  // The six directions a pilot can command, exactly.
  for (const Eigen::Vector3d& q :
       std::vector<Eigen::Vector3d>{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}) {
    double best = -1;
    for (const auto& d : dirs) best = std::max(best, d.dot(q));
    EXPECT_GT(best, cos_tol) << q.transpose();
  }
}

TEST(RangeSensor, RaysWithoutASurfaceEndAtMaximumRange) {
  World w;  // nothing but the ground
  w.bounds_min = Eigen::Vector3d(-50, -50, 0);
  w.bounds_max = Eigen::Vector3d(50, 50, 20);
  const WorldIndex index(w);
  SensorParams p = Exact();
  p.range = 8.0;
  RangeSensor sensor(p, 1);
  Scan scan;
  const Eigen::Vector3d o(0, 0, 2);
  sensor.Take(index, o, &scan);
  int misses = 0;
  for (const Return& r : scan.returns) {
    const Eigen::Vector3d e = r.end_W.cast<double>();
    if (r.hit) {
      EXPECT_NEAR(e.z(), 0.0, 1e-4);
    } else {
      ++misses;
      EXPECT_NEAR((e - o).norm(), 8.0, 1e-4);
      // Misses are rays that cannot reach the ground within range.
      const Eigen::Vector3d d = (e - o).normalized();
      EXPECT_TRUE(d.z() >= 0 || -2.0 / d.z() > 8.0 - 1e-6);
    }
  }
  EXPECT_GT(misses, 0);
}

TEST(RangeSensor, DropoutRemovesAboutTheConfiguredShare) {
  const World w = Room();
  const WorldIndex index(w);
  SensorParams p = Exact();
  p.dropout = 0.2;
  RangeSensor sensor(p, 8);
  long total = 0;
  Scan scan;
  for (int k = 0; k < 10; ++k) {
    sensor.Take(index, {0, 0, 1.5}, &scan);
    total += static_cast<long>(scan.returns.size());
  }
  EXPECT_NEAR(total / 20000.0, 0.8, 0.02);
}

// ---------------------------------------------------------------- sensor -> map

TEST(ObservedMap, RealScansGiveOccupiedCellsOnSurfacesAndQueriesMatchBruteForce) {
  const World w = Room();
  const WorldIndex index(w);
  RangeSensor sensor(Exact(), 21);
  ObservedMap lazy(kRes, w.bounds_min, w.bounds_max, false, 5.0);
  ObservedMap eager(kRes, w.bounds_min, w.bounds_max, true, 5.0);
  Scan scan;
  for (const Eigen::Vector3d& o : {Eigen::Vector3d(0, 0, 1.5), Eigen::Vector3d(1.2, -2.0, 2.2),
                                   Eigen::Vector3d(-3.0, 1.0, 0.8)}) {
    sensor.Take(index, o, &scan);
    lazy.Insert(scan);
    eager.Insert(scan);
  }
  ASSERT_GT(lazy.OccupiedCentres().size(), 1000u);
  ASSERT_EQ(lazy.OccupiedCentres().size(), eager.OccupiedCentres().size());
  // Every occupied cell holds a piece of true surface: its centre is within half a cell
  // diagonal of it.
  const double half_diag = 0.5 * std::sqrt(3.0) * kRes + 1e-6;
  for (const Eigen::Vector3f& c : lazy.OccupiedCentres()) {
    const Eigen::Vector3d p = c.cast<double>();
    const double surface = std::min(std::fabs(index.NearestDistance(p)), std::fabs(p.z()));
    ASSERT_LE(surface, half_diag) << "occupied cell at " << p.transpose() << " is off every surface";
  }
  // The tree of record agrees with the cache everywhere in the room, lazy and eager.
  ExpectTreeAgrees(lazy, Eigen::Vector3i(-62, -62, -2), Eigen::Vector3i(62, 62, 45), "lazy");
  ExpectTreeAgrees(eager, Eigen::Vector3i(-62, -62, -2), Eigen::Vector3i(62, 62, 45), "eager");
  // Queries against brute force over the occupied centres.
  Rng rng(4);
  std::vector<Eigen::Vector3d> centres;
  for (const auto& c : lazy.OccupiedCentres()) centres.push_back(c.cast<double>());
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0.2, 3.8));
    double brute = 1e9;
    for (const auto& c : centres) brute = std::min(brute, (c - p).norm());
    ASSERT_NEAR(lazy.Clearance(p, 100.0), brute, 1e-5);
    const double radius = rng.Uniform(0.2, 2.0);
    std::vector<Eigen::Vector3d> out;
    lazy.OccupiedWithin(p, radius, &out);
    long want = 0, borderline = 0;
    for (const auto& c : centres) {
      const double d = (c - p).norm();
      if (std::fabs(d - radius) < 1e-4) ++borderline;
      else if (d < radius) ++want;
    }
    ASSERT_GE(static_cast<long>(out.size()), want);
    ASSERT_LE(static_cast<long>(out.size()), want + borderline);
    for (const auto& q : out) ASSERT_LE((q - p).norm(), radius + 1e-4);
  }
}

// The monitor's query every step reuses a ball of centres around the vehicle: along a walk
// its answers (points and order) are a fresh map's, a scan that adds occupied cells is seen at
// once, and a copy or an assignment answers from its own cells.
TEST(ObservedMap, SmallQueriesAlongAWalkAnswerAsAFreshMapDoes) {
  const World w = Room();
  const WorldIndex index(w);
  RangeSensor sensor(Exact(), 21);
  ObservedMap map(kRes, w.bounds_min, w.bounds_max, false, 5.0);
  Scan scan;
  sensor.Take(index, Eigen::Vector3d(0, 0, 1.5), &scan);
  map.Insert(scan);
  auto fresh_answer = [](const ObservedMap& m, const Eigen::Vector3d& p, double r) {
    const ObservedMap copy = m;  // a copy starts with no ball
    std::vector<Eigen::Vector3d> out;
    copy.OccupiedWithin(p, r, &out);
    return out;
  };
  std::vector<Eigen::Vector3d> got;
  long nonempty = 0;
  for (int k = 0; k < 300; ++k) {
    // 1 cm steps towards a wall, the radius swinging as the monitor's does with speed.
    const Eigen::Vector3d p(-3.0 + 0.01 * k, 0.3 * std::sin(0.05 * k), 1.5);
    const double r = 1.2 + 0.6 * std::sin(0.11 * k);
    got.clear();
    map.OccupiedWithin(p, r, &got);
    ASSERT_EQ(got, fresh_answer(map, p, r)) << "step " << k;
    nonempty += !got.empty();
    if (k == 150) {  // a scan from elsewhere adds occupied cells near the walk
      const size_t before = map.OccupiedCentres().size();
      sensor.Take(index, Eigen::Vector3d(-1.0, 2.5, 1.0), &scan);
      map.Insert(scan);
      ASSERT_GT(map.OccupiedCentres().size(), before);
    }
  }
  EXPECT_GT(nonempty, 100);
  // Assigned another map's cells, a map answers from them, not from its old ball.
  ObservedMap other(kRes, w.bounds_min, w.bounds_max, false, 5.0);
  const Eigen::Vector3d p(0.0, 0.0, 1.5);
  std::vector<Eigen::Vector3d> a, b;
  map.OccupiedWithin(p, 2.0, &a);
  ASSERT_FALSE(a.empty());
  map = other;
  map.OccupiedWithin(p, 2.0, &b);
  EXPECT_TRUE(b.empty());
}

}  // namespace
}  // namespace skystop
