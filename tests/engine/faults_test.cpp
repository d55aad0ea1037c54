// Faults (engine/faults.h) seen from inside a trial: what the map holds under sensor
// dropout and map latency, and that the off value of every fault is the trial without it.
#include "engine/param_table.h"
#include "engine/trial.h"

#include <gtest/gtest.h>

namespace skystop {
namespace {

TrialConfig Config(const std::vector<std::string>& faults) {
  return MakeTrialConfig("forest", "operator", safety::Method::kOn, 4, 0, ParseOverrides(faults, "--fault"));
}

void FlyTo(Trial* t, double until) {
  while (!t->Done() && t->t() < until - 1e-9) t->Step();
}

TEST(Faults, MapLatencyDelaysEveryScan) {
  Trial now(Config({})), late(Config({"map.latency=1.0"}));
  FlyTo(&now, 0.9);
  FlyTo(&late, 0.9);
  EXPECT_GT(now.map().FreeCells(), 0u);
  EXPECT_EQ(late.map().FreeCells(), 0u) << "no scan is due before t = 1 s";
  EXPECT_TRUE(late.map().OccupiedCentres().empty());
  FlyTo(&late, 1.1);
  EXPECT_GT(late.map().FreeCells(), 0u) << "the first scan arrives at 1 s";
}

TEST(Faults, SensorDropoutStarvesTheMap) {
  Trial full(Config({})), starved(Config({"sensor.dropout=0.9"}));
  FlyTo(&full, 2.0);
  FlyTo(&starved, 2.0);
  EXPECT_LT(starved.map().FreeCells(), 0.8 * full.map().FreeCells());
  EXPECT_LT(starved.map().OccupiedCentres().size(), full.map().OccupiedCentres().size());
}

// Every fault at its off value is the same trial as no fault, summary for summary.
TEST(Faults, OffValuesChangeNothing) {
  Trial plain(Config({}));
  plain.RunToEnd();
  Trial off(Config({"sensor.dropout=0", "sensor.noise=0", "map.latency=0", "state.noise=0", "state.bias=0",
                    "rotor.efficiency=1", "wind.speed=0", "wind.gust=0"}));
  off.RunToEnd();
  TrialSummary a = plain.Summary(), b = off.Summary();
  b.overrides.clear();
  for (TrialSummary* s : {&a, &b})
    for (StopEvent& e : s->stops) e.plan_time_us = 0;
  EXPECT_EQ(SummaryJson(a), SummaryJson(b));
}

}  // namespace
}  // namespace skystop
