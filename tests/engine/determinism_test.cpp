// Determinism (STYLE rule 2): the same config and seed give the same summary and the same
// trajectory, bit for bit; a different seed gives a different forest.
#include "engine/trial.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <tuple>
#include <vector>

namespace skystop {
namespace {

// The summary with the one wall-clock figure (stops[*].plan_time_us) removed.
std::string StripPlanTime(const std::string& summary_json) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(summary_json);
  for (auto& s : j["stops"]) s.erase("plan_time_us");
  return j.dump();
}

struct Flight {
  std::string summary;
  std::vector<TrajectoryRow> rows;
  size_t stops = 0;
};

Flight FlyOnce(const std::string& world, uint64_t seed, safety::Method method, long clock_start) {
  const TrialConfig cfg = MakeTrialConfig(world, "operator", method, seed, 8.0);
  // A fake wall clock that differs between runs: only plan_time_us may depend on it.
  long now = clock_start;
  Trial trial(cfg, [&now] { return now += 37; });
  trial.RunToEnd();
  Flight r;
  r.summary = StripPlanTime(SummaryJson(trial.Summary()));
  r.rows = trial.Trajectory();
  r.stops = trial.Summary().stops.size();
  return r;
}

void ExpectSameRows(const std::vector<TrajectoryRow>& a, const std::vector<TrajectoryRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const TrajectoryRow &x = a[i], &y = b[i];
    // Bit-for-bit: exact equality (NaN c_stop_min compared as NaN).
    auto same = [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); };
    ASSERT_TRUE(same(x.t, y.t)) << "row " << i;
    ASSERT_TRUE(x.p == y.p) << "row " << i << ": " << x.p.transpose() << " vs " << y.p.transpose();
    ASSERT_TRUE(x.v == y.v) << "row " << i;
    ASSERT_TRUE(same(x.yaw, y.yaw)) << "row " << i;
    ASSERT_EQ(x.state, y.state) << "row " << i;
    ASSERT_TRUE(same(x.c_stop_min, y.c_stop_min)) << "row " << i;
    ASSERT_TRUE(same(x.obstacle_distance, y.obstacle_distance)) << "row " << i;
    ASSERT_TRUE(x.cmd.v_W == y.cmd.v_W) << "row " << i;
  }
}

TEST(Determinism, SameSeedSameSummaryAndTrajectory) {
  for (const auto& [world, method] :
       std::vector<std::tuple<std::string, safety::Method>>{
           {"forest", safety::Method::kOn}, {"warehouse", safety::Method::kOn},
           {"forest", safety::Method::kLimiter}}) {
    SCOPED_TRACE(world + " " + MethodName(method));
    const Flight a = FlyOnce(world, 4, method, 1000);
    const Flight b = FlyOnce(world, 4, method, 987654321);
    EXPECT_EQ(a.summary, b.summary);
    ExpectSameRows(a.rows, b.rows);
    EXPECT_GT(a.rows.size(), 100u);
  }
}

TEST(Determinism, DifferentSeedsGiveDifferentForests) {
  std::vector<std::vector<double>> forests;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const World w = LoadWorld("forest", seed);
    ASSERT_GT(w.obstacles.size(), 50u) << "seed " << seed;
    std::vector<double> f;
    for (const Obstacle& o : w.obstacles) {
      f.push_back(o.origin_W.x());
      f.push_back(o.origin_W.y());
      f.push_back(o.radius);
      f.push_back(o.height);
    }
    // The same seed again: the same forest.
    const World again = LoadWorld("forest", seed);
    ASSERT_EQ(again.obstacles.size(), w.obstacles.size());
    for (size_t i = 0; i < w.obstacles.size(); ++i)
      ASSERT_EQ(again.obstacles[i].origin_W, w.obstacles[i].origin_W);
    forests.push_back(f);
  }
  for (size_t i = 0; i < forests.size(); ++i)
    for (size_t j = i + 1; j < forests.size(); ++j)
      EXPECT_NE(forests[i], forests[j]) << "seeds " << i << " and " << j;
}

TEST(Determinism, DifferentSeedsFlyDifferentTrials) {
  const Flight a = FlyOnce("forest", 1, safety::Method::kOn, 0);
  const Flight b = FlyOnce("forest", 2, safety::Method::kOn, 0);
  // Not just the seed field: the flights themselves differ.
  ASSERT_FALSE(a.rows.empty());
  ASSERT_FALSE(b.rows.empty());
  const size_t n = std::min(a.rows.size(), b.rows.size());
  EXPECT_FALSE(a.rows[n - 1].p == b.rows[n - 1].p);
}

}  // namespace
}  // namespace skystop
