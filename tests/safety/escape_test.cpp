// Escape grid filtering and costs; stratified sampling counts and strata boundaries.
#include "safety/escape.h"
#include "safety/local_obstacles.h"
#include "tests/safety/test_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

namespace skystop::safety {
namespace {

using testing::TestMap;

// Costs whose rank differs from their index: cost of index i is perm[i].
std::vector<double> PermutedCosts(int n, unsigned seed) {
  std::vector<double> c(n);
  std::iota(c.begin(), c.end(), 0.0);
  std::mt19937 g(seed);
  std::shuffle(c.begin(), c.end(), g);
  return c;
}

TEST(Stratified, ThousandCostsDrawTheQuotaFromEachStratum) {
  SafetyParams p;
  const std::vector<double> costs = PermutedCosts(1000, 3);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    std::vector<int> out;
    StratifiedSample(p, costs, seed, &out);
    ASSERT_EQ(out.size(), 100u);
    int counts[4] = {0, 0, 0, 0};
    std::set<int> unique(out.begin(), out.end());
    EXPECT_EQ(unique.size(), out.size());
    for (size_t i = 0; i < out.size(); ++i) {
      const double rank = costs[out[i]];  // cost == rank here
      counts[rank < 10 ? 0 : rank < 100 ? 1 : rank < 500 ? 2 : 3]++;
      if (i > 0) {
        EXPECT_LT(costs[out[i - 1]], costs[out[i]]);  // sorted by cost
      }
    }
    EXPECT_EQ(counts[0], 10);
    EXPECT_EQ(counts[1], 40);
    EXPECT_EQ(counts[2], 30);
    EXPECT_EQ(counts[3], 20);
  }
}

TEST(Stratified, SmallListsTakeWholeStrata) {
  SafetyParams p;
  std::vector<int> out;
  StratifiedSample(p, {}, 1, &out);
  EXPECT_TRUE(out.empty());
  // Five points: every stratum holds fewer than its quota, so all are taken, in cost order.
  StratifiedSample(p, {5, 1, 4, 2, 3}, 1, &out);
  EXPECT_EQ(out, (std::vector<int>{1, 3, 4, 2, 0}));
  // 150 points: boundaries ceil(1.5) = 2, 15, 75, 150 -> 2 + 13 + 30 + 20 = 65 samples.
  const std::vector<double> costs = PermutedCosts(150, 9);
  StratifiedSample(p, costs, 4, &out);
  int counts[4] = {0, 0, 0, 0};
  for (int i : out) {
    const double r = costs[i];
    counts[r < 2 ? 0 : r < 15 ? 1 : r < 75 ? 2 : 3]++;
  }
  EXPECT_EQ(counts[0], 2);
  EXPECT_EQ(counts[1], 13);
  EXPECT_EQ(counts[2], 30);
  EXPECT_EQ(counts[3], 20);
}

TEST(Stratified, DeterministicPerSeed) {
  SafetyParams p;
  const std::vector<double> costs = PermutedCosts(1000, 5);
  std::vector<int> a, b, c;
  StratifiedSample(p, costs, 42, &a);
  StratifiedSample(p, costs, 42, &b);
  StratifiedSample(p, costs, 43, &c);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Stratified, TiesAreBrokenByIndex) {
  SafetyParams p;
  std::vector<int> out;
  StratifiedSample(p, std::vector<double>(8, 1.0), 7, &out);
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(SplitMixRng, BelowStaysInRangeAndCoversIt) {
  SplitMixRng r(1);
  std::set<uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const uint64_t x = r.Below(7);
    ASSERT_LT(x, 7u);
    seen.insert(x);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(EscapeGrid, KeepsOnlyObservedFreeClearAheadInBounds) {
  SafetyParams p;
  TestMap map(0.1);
  map.AddFree({-10, -10, 0}, {10, 10, 5});
  map.AddUnknown({1.0, 0.5, 0}, {10, 10, 5});  // an unobserved region ahead-left
  map.AddBox({1.5, -0.3, 1.0}, {1.7, -0.1, 2.0});  // an obstacle ahead-right
  const Eigen::Vector3d x(0, 0, 1.5), v(2, 0, 0);
  LocalObstacles obs;
  obs.Build(map, x, 6.0, 0.3);
  Bounds bounds;
  bounds.lo_W = {-10, -10, 0};
  bounds.hi_W = {10, 10, 1.9};
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> cost;
  BuildEscapeGrid(p, x, v, map, obs, bounds, &pts, &cost);
  ASSERT_FALSE(pts.empty());
  ASSERT_EQ(pts.size(), cost.size());
  const double inset = p.vehicle_radius + p.collision_margin;
  const double L = GridHalfExtent(p, 2.0);
  EXPECT_NEAR(L, 4.0 / 10.0 + 1.0, 1e-12);
  bool has_on_line = false;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d& e = pts[i];
    EXPECT_GE(e.x() - x.x(), 0.0) << "behind";
    EXPECT_EQ(map.OccupancyAt(e), Occupancy::kFree);
    EXPECT_GE(map.Clearance(e, 10.0), inset - 1e-12);
    EXPECT_LE(e.z(), 1.9 - inset + 1e-12);
    EXPECT_LE(std::abs(e.y()), L + 1e-9);
    // The cost formula: 0.7 q - 0.3 min(d, 1).
    const double q = std::hypot(e.y() - x.y(), e.z() - x.z());
    const double d = std::min(map.Clearance(e, 10.0), 1.0);
    EXPECT_NEAR(cost[i], 0.7 * q - 0.3 * d, 1e-9);
    has_on_line = has_on_line || q < 1e-9;
  }
  EXPECT_TRUE(has_on_line);
}

TEST(EscapeGrid, FarClearanceIsNotOverRewarded) {
  SafetyParams p;
  EXPECT_DOUBLE_EQ(EscapeCost(p, 0.0, 1.0), EscapeCost(p, 0.0, 5.0));
  EXPECT_LT(EscapeCost(p, 0.0, 1.0), EscapeCost(p, 0.0, 0.5));  // clearance lowers cost
  EXPECT_LT(EscapeCost(p, 0.3, 1.0), EscapeCost(p, 0.6, 1.0));
}

TEST(LocalObstacles, ClearanceMatchesBruteForce) {
  TestMap map(0.1);
  std::mt19937 g(11);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 400; ++i) map.AddPoint({u(g), u(g), u(g)});
  LocalObstacles obs;
  obs.Build(map, Eigen::Vector3d::Zero(), 3.0, 0.3);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d q(u(g) * 0.5, u(g) * 0.5, u(g) * 0.5);
    const double cap = 0.2 + std::abs(u(g)) / 3.0;
    ASSERT_NEAR(obs.Clearance(q, cap), map.Clearance(q, cap), 1e-12);
    const double r = 0.255;
    ASSERT_EQ(obs.AnyWithin(q, r), map.Clearance(q, r) < r);
  }
  // Outside the gathered ball it falls back to the map, still exact.
  const Eigen::Vector3d far(2.9, 0, 0);
  EXPECT_NEAR(obs.Clearance(far, 1.0), map.Clearance(far, 1.0), 1e-12);
  EXPECT_GT(obs.fallbacks(), 0);
}

}  // namespace
}  // namespace skystop::safety
