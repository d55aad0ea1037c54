// The observed map against a frozen copy of itself: ReferenceObservedMap
// (reference_observed_map.{h,cpp}) is ObservedMap as it was before the map-update speed work
// of issue 12, kept verbatim. Whatever the map does to go faster, it must build the same map
// bit for bit. After every scan both maps are compared:
//  * every known cube of 4^3 cells, its known and occupied bits (so every cell's state:
//    unknown / free / occupied), as a set;
//  * the occupied-centre list, in order, bit for bit; FreeCells();
//  * the counters that describe the map (rays, new free, new occupied cells);
//  * the answers to OccupancyAt / Clearance / OccupiedWithin at random points (exact
//    equality, OccupiedWithin as a set: the same points, each exactly);
// and at the end of each run every cell over the bounds (plus a margin) through OccupancyAt.
// Scans: every scan of whole trials (forest and warehouse, the operator pilot, safety on),
// replayed from the trial's own sensor stream along its flown path, and random synthetic
// scans (origins inside and outside the bounds, rays that leave them, zero-length rays, rays
// along the axes and through cell corners, hits and misses), lazy and eager OcTree, several
// carve ranges and resolutions; the OcTrees of record are compared leaf by leaf.
#include "reference_observed_map.h"

#include "engine/observed_map.h"
#include "safety/random.h"
#include "engine/sensor.h"
#include "engine/trial.h"
#include "engine/world.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

namespace skystop {
namespace {

using reference::ReferenceObservedMap;
using safety::Occupancy;

struct CubeBits {
  int x, y, z;
  uint64_t known, occ;
  bool operator<(const CubeBits& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
  bool operator==(const CubeBits& o) const {
    return x == o.x && y == o.y && z == o.z && known == o.known && occ == o.occ;
  }
};

template <class Map>
std::vector<CubeBits> Cubes(const Map& m) {
  std::vector<CubeBits> v;
  m.ForEachKnownCube([&v](int x, int y, int z, uint64_t known, uint64_t occ) {
    v.push_back({x, y, z, known, occ});
  });
  std::sort(v.begin(), v.end());
  return v;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The region a map of these bounds stores, in cells (as ObservedMap computes it).
struct CellBox {
  Eigen::Vector3i lo, hi;
  CellBox(double res, const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = static_cast<int>(std::floor((lo_W[i] - 1.0) / res));
      hi[i] = static_cast<int>(std::floor((hi_W[i] + 1.0) / res));
    }
  }
};

/// Compares the two maps; returns false (with failures recorded) at the first difference.
class Comparer {
 public:
  Comparer(double res, const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W, uint64_t seed)
      : res_(res), lo_W_(lo_W), hi_W_(hi_W), box_(res, lo_W, hi_W), rng_(seed) {}

  /// The cheap-enough-for-every-scan comparison. `near` centres half of the random queries.
  bool AfterScan(const ObservedMap& m, const ReferenceObservedMap& r, const Eigen::Vector3d& near,
                 const std::string& what) {
    EXPECT_EQ(m.FreeCells(), r.FreeCells()) << what;
    if (m.FreeCells() != r.FreeCells()) return false;
    const auto& a = m.OccupiedCentres();
    const auto& b = r.OccupiedCentres();
    EXPECT_EQ(a.size(), b.size()) << what;
    if (a.size() != b.size()) return false;
    if (!a.empty() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) != 0) {
      for (size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(a[i])) != 0) {
          ADD_FAILURE() << what << ": occupied centre " << i << " differs: " << a[i].transpose()
                        << " vs " << b[i].transpose();
          return false;
        }
    }
    const std::vector<CubeBits> ca = Cubes(m), cb = Cubes(r);
    EXPECT_EQ(ca.size(), cb.size()) << what << ": number of known cubes";
    for (size_t i = 0; i < std::min(ca.size(), cb.size()); ++i) {
      if (!(ca[i] == cb[i])) {
        ADD_FAILURE() << what << ": cube (" << cb[i].x << ", " << cb[i].y << ", " << cb[i].z
                      << ") known " << std::hex << cb[i].known << " occ " << cb[i].occ
                      << ", the map has cube (" << std::dec << ca[i].x << ", " << ca[i].y << ", "
                      << ca[i].z << ") known " << std::hex << ca[i].known << " occ " << ca[i].occ;
        return false;
      }
    }
    if (ca.size() != cb.size()) return false;
    cubes_ = cb.size();
    return Queries(m, r, near, what, 60);
  }

  /// Queries at random points: half within 4 m of `near`, half anywhere over the bounds.
  bool Queries(const ObservedMap& m, const ReferenceObservedMap& r, const Eigen::Vector3d& near,
               const std::string& what, int n) {
    std::vector<Eigen::Vector3d> pa, pb;
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d p;
      if (k % 2 == 0) {
        p = near + Eigen::Vector3d(rng_.Uniform(-4, 4), rng_.Uniform(-4, 4), rng_.Uniform(-4, 4));
      } else {
        for (int i = 0; i < 3; ++i) p[i] = rng_.Uniform(lo_W_[i] - 1.5, hi_W_[i] + 1.5);
      }
      if (m.OccupancyAt(p) != r.OccupancyAt(p)) {
        ADD_FAILURE() << what << ": OccupancyAt(" << p.transpose() << ")";
        return false;
      }
      const double cap = rng_.Uniform(0.2, 6.0);
      const double qa = m.Clearance(p, cap), qb = r.Clearance(p, cap);
      if (!SameBits(qa, qb)) {
        ADD_FAILURE() << what << ": Clearance(" << p.transpose() << ") " << qa << " vs " << qb;
        return false;
      }
      const double radius = rng_.Uniform(0.1, 4.0);
      pa.clear();
      pb.clear();
      m.OccupiedWithin(p, radius, &pa);
      r.OccupiedWithin(p, radius, &pb);
      // The same points (the reference's come in its KD-tree's order, the map's in its
      // blocks'; the contract is unsorted), each exactly.
      auto lexicographic = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
      };
      std::sort(pa.begin(), pa.end(), lexicographic);
      std::sort(pb.begin(), pb.end(), lexicographic);
      if (pa != pb) {
        for (size_t i = 0; i < pa.size() && i < pb.size(); ++i) if (pa[i] != pb[i]) { printf("%zu: %.17g %.17g %.17g vs %.17g %.17g %.17g\n", i, pa[i].x(), pa[i].y(), pa[i].z(), pb[i].x(), pb[i].y(), pb[i].z()); }
        ADD_FAILURE() << what << ": OccupiedWithin(" << p.transpose() << ", " << radius << ") "
                      << pa.size() << " vs " << pb.size() << " points (or which)";
        return false;
      }
    }
    return true;
  }

  /// Every cell over the stored region and a margin of three cells, through OccupancyAt at
  /// the cell centres; and the known-cube dump agrees with OccupancyAt and the counts.
  bool AllCells(const ObservedMap& m, const ReferenceObservedMap& r, const std::string& what) {
    long known = 0, cells = 0;
    for (int z = box_.lo.z() - 3; z <= box_.hi.z() + 3; ++z)
      for (int y = box_.lo.y() - 3; y <= box_.hi.y() + 3; ++y)
        for (int x = box_.lo.x() - 3; x <= box_.hi.x() + 3; ++x) {
          const Eigen::Vector3d p((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_);
          const Occupancy a = m.OccupancyAt(p), b = r.OccupancyAt(p);
          ++cells;
          if (a != b) {
            ADD_FAILURE() << what << ": cell (" << x << ", " << y << ", " << z << ") "
                          << int(a) << " vs reference " << int(b);
            return false;
          }
          known += b != Occupancy::kUnknown;
        }
    EXPECT_EQ(size_t(known), r.FreeCells() + r.OccupiedCentres().size()) << what;
    long dumped = 0;
    bool ok = true;
    m.ForEachKnownCube([&](int cx, int cy, int cz, uint64_t kn, uint64_t occ) {
      for (int bit = 0; bit < 64 && ok; ++bit) {
        const int x = cx * 4 + (bit & 3), y = cy * 4 + ((bit >> 2) & 3), z = cz * 4 + (bit >> 4);
        const Occupancy want = !((kn >> bit) & 1) ? Occupancy::kUnknown
                               : ((occ >> bit) & 1) ? Occupancy::kOccupied
                                                    : Occupancy::kFree;
        dumped += want != Occupancy::kUnknown;
        if (m.OccupancyAt(Eigen::Vector3d((x + 0.5) * res_, (y + 0.5) * res_, (z + 0.5) * res_)) != want) {
          ADD_FAILURE() << what << ": the cube dump disagrees with OccupancyAt at " << x << ", " << y << ", " << z;
          ok = false;
        }
      }
    });
    EXPECT_EQ(dumped, known) << what;
    cells_ = cells;
    known_ = known;
    return ok && dumped == known;
  }

  size_t cubes() const { return cubes_; }
  long cells() const { return cells_; }
  long known() const { return known_; }

 private:
  double res_;
  Eigen::Vector3d lo_W_, hi_W_;
  CellBox box_;
  Rng rng_;
  size_t cubes_ = 0;
  long cells_ = 0, known_ = 0;
};

bool SameStats(const MapUpdateStats& a, const MapUpdateStats& b, const std::string& what) {
  EXPECT_EQ(a.rays, b.rays) << what;
  EXPECT_EQ(a.new_free, b.new_free) << what;
  EXPECT_EQ(a.new_occupied, b.new_occupied) << what;
  return a.rays == b.rays && a.new_free == b.new_free && a.new_occupied == b.new_occupied;
}

/// The OcTrees of record, leaf by leaf (key, depth, log-odds bit for bit).
void ExpectSameTrees(const octomap::OcTree& a, const octomap::OcTree& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.getNumLeafNodes(), b.getNumLeafNodes()) << what;
  auto ia = a.begin_leafs(), ib = b.begin_leafs();
  size_t n = 0;
  for (; ia != a.end_leafs() && ib != b.end_leafs(); ++ia, ++ib, ++n) {
    ASSERT_TRUE(ia.getKey() == ib.getKey()) << what << ": leaf " << n;
    ASSERT_EQ(ia.getDepth(), ib.getDepth()) << what << ": leaf " << n;
    const float va = ia->getLogOdds(), vb = ib->getLogOdds();
    ASSERT_EQ(std::memcmp(&va, &vb, sizeof va), 0) << what << ": leaf " << n << " " << va << " vs " << vb;
  }
  EXPECT_TRUE(ia == a.end_leafs() && ib == b.end_leafs()) << what;
}

// ---------------------------------------------------------------- whole trials

struct TrialRun {
  int scans = 0;
  double t = 0;
};

/// Flies a whole trial. At each of its scans the same scan is taken by a second sensor with
/// the trial's seed from the trial's body position (the trial's own schedule), so the stream
/// of scans equals the trial's; it goes into a fresh ObservedMap and into the reference, and
/// the two are compared. At the end the replayed map must also equal the trial's own map.
TrialRun FlyAndCompare(const std::string& world, uint64_t seed) {
  const TrialConfig cfg = MakeTrialConfig(world, "operator", safety::Method::kOn, seed, 0);
  Trial trial(cfg);
  RangeSensor sensor(cfg.sensor, cfg.seed);
  const WorldIndex index(cfg.world, 1.0);
  const SensorParams& sp = cfg.sensor;
  ObservedMap map(sp.map_resolution, cfg.world.bounds_min, cfg.world.bounds_max, sp.eager_octree,
                  sp.carve_range);
  ReferenceObservedMap ref(sp.map_resolution, cfg.world.bounds_min, cfg.world.bounds_max,
                           sp.eager_octree, sp.carve_range);
  Comparer cmp(sp.map_resolution, cfg.world.bounds_min, cfg.world.bounds_max, seed * 7 + 1);
  Scan scan;
  double next_scan = 0;
  TrialRun run;
  while (!trial.Done()) {
    if (trial.t() + 1e-9 >= next_scan) {
      sensor.Take(index, trial.body().p_W, &scan);
      next_scan += 1.0 / sp.rate_hz;
      const std::string what = world + " seed " + std::to_string(seed) + " scan " +
                               std::to_string(run.scans) + " t " + std::to_string(trial.t());
      const MapUpdateStats sa = map.Insert(scan), sb = ref.Insert(scan);
      ++run.scans;
      if (!SameStats(sa, sb, what)) return run;
      if (!cmp.AfterScan(map, ref, scan.origin_W, what)) return run;
    }
    trial.Step();
  }
  run.t = trial.t();
  const std::string what = world + " seed " + std::to_string(seed) + " at the end";
  EXPECT_TRUE(cmp.AllCells(map, ref, what));
  EXPECT_TRUE(cmp.Queries(map, ref, trial.body().p_W, what, 2000));
  // The replay is the trial's own stream of scans: its map is the same.
  EXPECT_EQ(trial.map().FreeCells(), map.FreeCells()) << what;
  EXPECT_TRUE(trial.map().OccupiedCentres() == map.OccupiedCentres()) << what;
  EXPECT_TRUE(Cubes(trial.map()) == Cubes(map)) << what;
  std::printf("[ %s seed %llu ] %d scans over %.1f s of flight (%s); at the end %zu known cubes, "
              "%ld of %ld cells known, %zu occupied\n",
              world.c_str(), static_cast<unsigned long long>(seed), run.scans, run.t,
              trial.Summary().outcome.c_str(), cmp.cubes(), cmp.known(), cmp.cells(),
              map.OccupiedCentres().size());
  return run;
}

TEST(ReferenceMap, WholeForestTrialEveryScanSameMapAsTheReference) {
  const TrialRun r = FlyAndCompare("forest", 3);
  EXPECT_GT(r.scans, 100);
}

TEST(ReferenceMap, WholeWarehouseTrialEveryScanSameMapAsTheReference) {
  const TrialRun r = FlyAndCompare("warehouse", 3);
  EXPECT_GT(r.scans, 100);
}

TEST(ReferenceMap, SecondForestTrialSameMapAsTheReference) {
  const TrialRun r = FlyAndCompare("forest", 11);
  EXPECT_GT(r.scans, 50);
}

// ---------------------------------------------------------------- synthetic scans

struct Synthetic {
  double res;
  Eigen::Vector3d lo, hi;
  bool eager;
  double carve;
  const char* name;
};

/// A random scan: an origin (sometimes outside the bounds, sometimes exactly on a cell
/// corner), then a mix of rays: random directions and lengths (some leaving the bounds),
/// zero-length rays, rays along the axes, rays from corner to corner (diagonals through
/// cell corners), rays ending on cell faces, very short rays, and rays that start and end
/// outside the bounds and cross them. Hit or miss at random.
Scan RandomScan(const Synthetic& s, Rng* rng, int rays) {
  Scan scan;
  const Eigen::Vector3d size = s.hi - s.lo;
  auto corner = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d c;
    for (int i = 0; i < 3; ++i) c[i] = std::round(p[i] / s.res) * s.res;
    return c;
  };
  Eigen::Vector3d o;
  const double kind = rng->Uniform();
  for (int i = 0; i < 3; ++i) o[i] = rng->Uniform(s.lo[i] - 2.5, s.hi[i] + 2.5);
  if (kind < 0.6) {
    for (int i = 0; i < 3; ++i) o[i] = rng->Uniform(s.lo[i] + 0.1 * size[i], s.hi[i] - 0.1 * size[i]);
  }
  if (kind > 0.8) o = corner(o);
  scan.origin_W = o;
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(),  Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitX(),
                                   -Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ()};
  for (int k = 0; k < rays; ++k) {
    Eigen::Vector3d e;
    const double u = rng->Uniform();
    if (u < 0.03) {
      e = o;  // zero length
    } else if (u < 0.15) {
      e = o + axes[int(rng->Uniform() * 6) % 6] * rng->Uniform(0, 6);
    } else if (u < 0.22) {
      // Corner to corner: from the corner nearest the origin along a lattice diagonal.
      const Eigen::Vector3d c = corner(o);
      const int n = 1 + int(rng->Uniform() * 30);
      Eigen::Vector3d d(rng->Uniform() < 0.5 ? -1 : 1, rng->Uniform() < 0.5 ? -1 : 1,
                        rng->Uniform() < 0.5 ? -1 : (rng->Uniform() < 0.3 ? 0 : 1));
      if (rng->Uniform() < 0.3) d[int(rng->Uniform() * 3) % 3] *= 2;
      e = c + d * (n * s.res);
      scan.returns.push_back({e.cast<float>(), rng->Uniform() < 0.5});
      continue;
    } else if (u < 0.28) {
      e = corner(o + Eigen::Vector3d(rng->Uniform(-4, 4), rng->Uniform(-4, 4), rng->Uniform(-4, 4)));
    } else if (u < 0.33) {
      e = o + Eigen::Vector3d(rng->Uniform(-1, 1), rng->Uniform(-1, 1), rng->Uniform(-1, 1)) * s.res;
    } else if (u < 0.40) {
      // Start and end well outside: a ray that crosses the region (or misses it).
      Eigen::Vector3d d(rng->Normal(), rng->Normal(), rng->Normal());
      d.normalize();
      e = o + d * rng->Uniform(10, 25);
    } else {
      Eigen::Vector3d d(rng->Normal(), rng->Normal(), rng->Normal());
      if (rng->Uniform() < 0.2) d[int(rng->Uniform() * 3) % 3] = 0;  // in an axis plane
      d.normalize();
      e = o + d * rng->Uniform(0, 9);
    }
    scan.returns.push_back({e.cast<float>(), rng->Uniform() < 0.6});
  }
  return scan;
}

void SyntheticRun(const Synthetic& s, uint64_t seed, int scans, int rays, bool all_cells = true) {
  Rng rng(seed);
  ObservedMap map(s.res, s.lo, s.hi, s.eager, s.carve);
  ReferenceObservedMap ref(s.res, s.lo, s.hi, s.eager, s.carve);
  Comparer cmp(s.res, s.lo, s.hi, seed + 99);
  for (int k = 0; k < scans; ++k) {
    // Origins drift in a small part of the region so that it fills in (the known-space
    // shortcuts get exercised), with some scans from anywhere.
    Scan scan = RandomScan(s, &rng, rays);
    const std::string what = std::string(s.name) + " scan " + std::to_string(k);
    const MapUpdateStats sa = map.Insert(scan), sb = ref.Insert(scan);
    ASSERT_TRUE(SameStats(sa, sb, what));
    ASSERT_TRUE(cmp.AfterScan(map, ref, scan.origin_W, what));
    if (all_cells && k % 50 == 49) {
      ASSERT_TRUE(cmp.AllCells(map, ref, what));
    }
  }
  if (all_cells) {
    ASSERT_TRUE(cmp.AllCells(map, ref, std::string(s.name) + " at the end"));
  }
  ExpectSameTrees(map.Tree(), ref.Tree(), std::string(s.name) + " tree");
}

TEST(ReferenceMap, RandomSyntheticScansLazyTree) {
  SyntheticRun({0.1, {-3, -2, 0}, {3.05, 2, 2.5}, false, 1e9, "lazy res 0.1"}, 1, 200, 400);
}

TEST(ReferenceMap, RandomSyntheticScansWithACarveRange) {
  SyntheticRun({0.1, {-3, -2, 0}, {3, 2.3, 2.5}, false, 1.7, "carve 1.7 res 0.1"}, 2, 200, 400);
}

TEST(ReferenceMap, RandomSyntheticScansExactCornersEagerTree) {
  // Resolution 0.25 is exact in binary: corners, faces and axis rays hit cell boundaries
  // exactly.
  SyntheticRun({0.25, {-2, -2, -1}, {3, 2, 2}, true, 1e9, "eager res 0.25"}, 3, 120, 300);
}

TEST(ReferenceMap, RandomSyntheticScansExactCornersLazyTreeShortCarve) {
  SyntheticRun({0.5, {-4, -3, -2}, {5, 4, 3}, false, 2.0, "carve 2 res 0.5"}, 4, 150, 300);
}

TEST(ReferenceMap, RandomSyntheticScansNegativeRegionFineCells) {
  SyntheticRun({0.05, {-9, -7, -3}, {-6, -5, -1}, false, 5.0, "res 0.05 negative"}, 5, 120, 500);
}

TEST(ReferenceMap, HugeRegionWithoutTheDenseGridsSameMapAsTheReference) {
  // 4 km x 4 km x 100 m at 0.1 m: too large for the dense block grid and the cubes' done
  // bits, so the map falls back to its hash map and asks the blocks. Scans stay near the
  // origin (an all-cell sweep of this region is out of reach; the cube sets are compared).
  Synthetic s{0.1, {-2000, -2000, -50}, {2000, 2000, 50}, false, 5.0, "huge region"};
  SyntheticRun(s, 7, 60, 400, /*all_cells=*/false);
  // The same scans in a region that gets the grids, shifted so that no boundary is a
  // multiple of 4 cells: the grids' edges.
  s = {0.1, {-3.37, -2.11, -0.93}, {3.21, 2.57, 2.49}, false, 5.0, "odd boundaries"};
  SyntheticRun(s, 7, 60, 400);
}

TEST(ReferenceMap, RaysThroughKnownBlocksWithExactTiesSameMapAsTheReference) {
  // Resolution 0.25 (exact in binary): a region of 3^3 blocks, the blocks x <= 0 known, then
  // rays from lattice points (cell, cube and block corners) along lattice directions, whose
  // crossings tie on two or three axes exactly, through the known blocks into the unknown
  // ones. (A version of the map that jumped through known blocks was checked with this, and
  // dropped: it did not pay.)
  const double res = 0.25;
  const Eigen::Vector3d lo(0, 0, 0), hi(6, 6, 6);  // cells -4 .. 28
  ObservedMap map(res, lo, hi);
  ReferenceObservedMap ref(res, lo, hi);
  Comparer cmp(res, lo, hi, 23);
  // Fill: a ray along x through every row of cells up to x = 16 (4 m, the face between the
  // blocks x = 0 and x = 1): the blocks x <= 0 are known, the blocks x = 1 unknown right
  // behind the faces the rays leave the known blocks by.
  for (int z = -4; z <= 28; ++z)
    for (int y = -4; y <= 28; ++y) {
      Scan scan;
      scan.origin_W = Eigen::Vector3d(-0.999, (y + 0.5) * res, (z + 0.5) * res);
      scan.returns = {{Eigen::Vector3f(3.99f, float((y + 0.5) * res), float((z + 0.5) * res)), false}};
      ASSERT_TRUE(SameStats(map.Insert(scan), ref.Insert(scan), "fill"));
    }
  ASSERT_TRUE(cmp.AfterScan(map, ref, Eigen::Vector3d(3, 3, 3), "after the fill"));
  Rng rng(29);
  const Eigen::Vector3i dirs[] = {{1, 1, 1}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}, {2, 1, 1}, {1, 2, 1},
                                  {1, 1, 2}, {2, 2, 1}, {3, 2, 1}, {1, 3, 3}, {4, 4, 1}, {1, 1, 4}};
  for (int k = 0; k < 200; ++k) {
    Scan scan;
    // An origin on the lattice in the known blocks (x cells 0..15, y and z 0..27), often on
    // a cube corner.
    Eigen::Vector3i oc;
    for (int i = 0; i < 3; ++i) oc[i] = int(rng.Uniform() * (i == 0 ? 16 : 28)) & (rng.Uniform() < 0.5 ? ~3 : ~0);
    scan.origin_W = oc.cast<double>() * res;
    for (int r = 0; r < 40; ++r) {
      const Eigen::Vector3i d = dirs[int(rng.Uniform() * 12) % 12];
      const int n = 4 + int(rng.Uniform() * 12);
      Eigen::Vector3i ec = oc + d * n;
      ec = ec.cwiseMin(27);
      scan.returns.push_back({(ec.cast<double>() * res).cast<float>(), rng.Uniform() < 0.5});
    }
    const std::string what = "lattice scan " + std::to_string(k);
    const MapUpdateStats sa = map.Insert(scan), sb = ref.Insert(scan);
    ASSERT_TRUE(SameStats(sa, sb, what));
    ASSERT_TRUE(cmp.AfterScan(map, ref, scan.origin_W, what));
  }
  ASSERT_TRUE(cmp.AllCells(map, ref, "lattice scans at the end"));
}

TEST(ReferenceMap, ManyScansFromOneSpotUntilNothingIsNew) {
  // A small room scanned again and again from nearly the same place: after the first scans
  // almost nothing is new, the case the fast paths exist for.
  const Synthetic s{0.1, {-2, -2, 0}, {2, 2, 2}, false, 5.0, "one spot"};
  Rng rng(6);
  ObservedMap map(s.res, s.lo, s.hi, s.eager, s.carve);
  ReferenceObservedMap ref(s.res, s.lo, s.hi, s.eager, s.carve);
  Comparer cmp(s.res, s.lo, s.hi, 17);
  const Eigen::Vector3d o0(0.13, -0.07, 1.02);
  for (int k = 0; k < 150; ++k) {
    Scan scan;
    scan.origin_W = o0 + Eigen::Vector3d(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rng.Uniform(-0.1, 0.1));
    for (int i = 0; i < 800; ++i) {
      Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
      d.normalize();
      // Walls of a box at +-1.8 m (hits), the open top a miss at 3 m.
      double t = 1e9;
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double wall = a == 2 ? (d[a] > 0 ? 1e9 : 0.0) : (d[a] > 0 ? 1.8 : -1.8);
        const double ta = (wall - scan.origin_W[a]) / d[a];
        if (ta > 0) t = std::min(t, ta);
      }
      const bool hit = t < 3.0;
      scan.returns.push_back({(scan.origin_W + d * (hit ? t : 3.0)).cast<float>(), hit});
    }
    const std::string what = std::string(s.name) + " scan " + std::to_string(k);
    const MapUpdateStats sa = map.Insert(scan), sb = ref.Insert(scan);
    ASSERT_TRUE(SameStats(sa, sb, what));
    ASSERT_TRUE(cmp.AfterScan(map, ref, scan.origin_W, what));
  }
  ASSERT_TRUE(cmp.AllCells(map, ref, "one spot at the end"));
  ExpectSameTrees(map.Tree(), ref.Tree(), "one spot tree");
}

}  // namespace
}  // namespace skystop
