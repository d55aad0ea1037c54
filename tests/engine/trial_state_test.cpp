// A trial's state saved and put back (engine/trial.h: TrialState, Save, Restore): a trial
// flown on from a restored state flies exactly as it flew from the save, bit for bit, and
// saving changes nothing. Over every safety mode, during a stop and a hold, with every
// fault, into another Trial object; and Physics alone with Bullet's contact points alive.
#include "engine/param_table.h"
#include "engine/trial.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace skystop {
namespace {

/// What a stretch of flight left behind: the summary so far and the rows logged in it.
struct Tape {
  std::string summary;
  std::vector<TrajectoryRow> rows;
  double t = 0;
};

Tape FlyFor(Trial* trial, double seconds) {
  const size_t first = trial->Trajectory().size();
  const double until = trial->t() + seconds;
  while (!trial->Done() && trial->t() < until - 1e-9) trial->Step();
  Tape tape;
  tape.summary = SummaryJson(trial->Summary());
  tape.rows.assign(trial->Trajectory().begin() + static_cast<long>(first), trial->Trajectory().end());
  tape.t = trial->t();
  return tape;
}

void ExpectSame(const Tape& a, const Tape& b) {
  EXPECT_EQ(a.summary, b.summary);
  EXPECT_EQ(a.t, b.t);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  auto same = [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); };
  for (size_t i = 0; i < a.rows.size(); ++i) {
    const TrajectoryRow &x = a.rows[i], &y = b.rows[i];
    ASSERT_TRUE(same(x.t, y.t) && x.p == y.p && x.v == y.v && same(x.yaw, y.yaw) && x.state == y.state &&
                same(x.c_stop_min, y.c_stop_min) && same(x.c_stop_distance, y.c_stop_distance) &&
                same(x.c_stop_point_z, y.c_stop_point_z) && same(x.obstacle_distance, y.obstacle_distance) &&
                x.cmd.v_W == y.cmd.v_W && same(x.cmd.yaw_rate, y.cmd.yaw_rate))
        << "row " << i << " at t = " << x.t << ": " << x.p.transpose() << " vs " << y.p.transpose();
  }
}

/// The check: fly to `save_at`, save, fly `span`; restore, fly `span` again. Both
/// stretches must be the same, and the same as a trial that never saved.
void CheckResumes(const TrialConfig& cfg, double save_at, double span) {
  Trial trial(cfg);
  FlyFor(&trial, save_at);
  ASSERT_FALSE(trial.Done()) << "the trial ended before the save at " << save_at << " s";
  const TrialState saved = trial.Save();
  const Tape first = FlyFor(&trial, span);
  trial.Restore(saved);
  EXPECT_EQ(trial.t(), saved.t);
  const Tape again = FlyFor(&trial, span);
  ExpectSame(first, again);
  Trial never_saved(cfg);
  FlyFor(&never_saved, save_at);
  ExpectSame(first, FlyFor(&never_saved, span));
  // Into another trial object built from the same config, which had flown elsewhere.
  Trial other(cfg);
  FlyFor(&other, save_at + 3.0);
  other.Restore(saved);
  ExpectSame(first, FlyFor(&other, span));
}

TEST(TrialState, FlyTenSaveFlyTwentyRestoreFlyTwentyAgain) {
  for (const char* world : {"forest", "warehouse"}) {
    SCOPED_TRACE(world);
    CheckResumes(MakeTrialConfig(world, "operator", safety::Method::kOn, 3, 0), 10.0, 20.0);
  }
}

TEST(TrialState, EverySafetyModeResumes) {
  // Safety off collides early in the forest: saved at 2 s, flown to its collision.
  for (const safety::Method m : {safety::Method::kOff, safety::Method::kBrake, safety::Method::kLimiter}) {
    SCOPED_TRACE(MethodName(m));
    CheckResumes(MakeTrialConfig("forest", "operator", m, 5, 0), 2.0, 20.0);
  }
}

/// Flies until the supervisor is in state `s`; false if the trial ended first.
bool FlyUntil(Trial* trial, safety::SupervisorState s) {
  while (!trial->Done() && trial->supervisor().state() != s) trial->Step();
  return !trial->Done();
}

TEST(TrialState, ResumesInTheMiddleOfAStopAndOfAHold) {
  const TrialConfig cfg = MakeTrialConfig("forest", "operator", safety::Method::kOn, 3, 0);
  for (const safety::SupervisorState s : {safety::SupervisorState::kStopping, safety::SupervisorState::kHolding}) {
    SCOPED_TRACE(safety::ToString(s));
    Trial trial(cfg);
    ASSERT_TRUE(FlyUntil(&trial, s)) << "no stop in this flight";
    for (int i = 0; i < 7; ++i) trial.Step();  // a few steps into it
    const TrialState saved = trial.Save();
    EXPECT_EQ(saved.supervisor.state(), s);
    const Tape first = FlyFor(&trial, 8.0);
    trial.Restore(saved);
    ExpectSame(first, FlyFor(&trial, 8.0));
  }
}

TEST(TrialState, ResumesUnderEveryFault) {
  const std::vector<std::string> faults = {"map.latency=0.3", "state.noise=0.02", "state.bias=0.05",
                                           "wind.speed=1.5", "wind.gust=0.5", "sensor.dropout=0.2",
                                           "rotor.efficiency=0.9", "rotor.fail_at=14"};
  const TrialConfig cfg =
      MakeTrialConfig("forest", "operator", safety::Method::kOn, 4, 0, ParseOverrides(faults, "--fault"));
  CheckResumes(cfg, 6.0, 10.0);
}

TEST(TrialState, PhysicsResumesWithBulletContactPointsAlive) {
  // In a trial Bullet keeps no contact point before the first contact ends it (a point
  // appears within 2 mm, which counts as touching). Physics' own Save/Restore also covers a
  // body resting on the ground, whose points the solver warm-starts from: rotors off, the
  // vehicle dropped from 5 cm, saved once it rests, stepped on, restored, stepped again.
  const TrialConfig cfg = MakeTrialConfig("forest", "operator", safety::Method::kOff, 1, 0);
  Physics physics(cfg.world, cfg.vehicle);
  RotorState rotors;
  physics.Reset(Eigen::Vector3d(0, 0, 0.08), 0.3, &rotors);
  physics.SetRotorForcesEnabled(false);
  const double dt = cfg.vehicle.Dt();
  for (int i = 0; i < 300; ++i) physics.Step(rotors, dt);
  ASSERT_LT(physics.Body().p_W.z(), 0.05) << "the vehicle did not land";
  const PhysicsState saved = physics.Save();
  ASSERT_GT(saved.ContactPoints(), 0) << "no contact points kept while resting on the ground";
  std::vector<BodyState> first;
  for (int i = 0; i < 200; ++i) {
    physics.Step(rotors, dt);
    first.push_back(physics.Body());
  }
  physics.SetBody(BodyState{});  // anywhere else, to be sure Restore puts it back
  physics.Restore(saved);
  for (int i = 0; i < 200; ++i) {
    physics.Step(rotors, dt);
    const BodyState b = physics.Body();
    ASSERT_TRUE(b.p_W == first[i].p_W && b.v_W == first[i].v_W && b.w_B == first[i].w_B &&
                b.q_WB.coeffs() == first[i].q_WB.coeffs())
        << "step " << i << ": " << b.p_W.transpose() << " vs " << first[i].p_W.transpose();
  }
}

/// Every known cube of a map, folded into one number (order-independent).
uint64_t MapDigest(const ObservedMap& m) {
  uint64_t h = 0;
  m.ForEachKnownCube([&](int x, int y, int z, uint64_t known, uint64_t occ) {
    uint64_t k = (uint64_t(uint32_t(x)) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(uint32_t(y)) << 21) ^ uint64_t(uint32_t(z));
    k ^= known * 0xC2B2AE3D27D4EB4Full;
    k ^= occ * 0x165667B19E3779F9ull;
    h += k * 0x27D4EB2F165667C5ull + (k >> 29);
  });
  return h;
}

TEST(TrialState, ACopyIsIndependentOfTheTrial) {
  // The saved map (whose cell blocks the trial shares until it writes to them) and the
  // supervisor are copies: flying on does not change them.
  Trial trial(MakeTrialConfig("warehouse", "operator", safety::Method::kOn, 2, 0));
  FlyFor(&trial, 5.0);
  const TrialState saved = trial.Save();
  const size_t free_cells = saved.map.FreeCells(), occupied = saved.map.OccupiedCentres().size();
  const int stops = saved.supervisor.stops_issued();
  const double t = saved.t;
  const uint64_t digest = MapDigest(saved.map);
  EXPECT_EQ(digest, MapDigest(trial.map()));
  FlyFor(&trial, 10.0);
  EXPECT_EQ(MapDigest(saved.map), digest) << "flying on wrote into the saved map's cells";
  EXPECT_NE(MapDigest(trial.map()), digest);
  EXPECT_GT(trial.map().FreeCells(), free_cells);
  EXPECT_EQ(saved.map.FreeCells(), free_cells);
  EXPECT_EQ(saved.map.OccupiedCentres().size(), occupied);
  EXPECT_EQ(saved.supervisor.stops_issued(), stops);
  EXPECT_EQ(saved.t, t);
  // A copy of a copy answers map queries as the original did at the save.
  TrialState copy = saved;
  const Eigen::Vector3d p = saved.body.p_W;
  EXPECT_EQ(copy.map.Clearance(p, 5.0), saved.map.Clearance(p, 5.0));
}

}  // namespace
}  // namespace skystop
