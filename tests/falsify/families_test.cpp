// The falsification families and search (app/falsify): every generated case is a valid world
// and pilot for the normal loaders, over many seeds and after search steps; the same
// parameters give the same text; the island plan splits the budget exactly and shards
// partition it; and a hand-aimed case behaves as aimed (a wall across a constant stick:
// off collides where the monitor sees it, on does not).
#include "app/falsify/families.h"
#include "app/falsify/search.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/pilots.h"
#include "engine/trial.h"
#include "engine/world.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace skystop::app::falsify {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/skystop_falsify_test_XXXXXX";
    if (!mkdtemp(tmpl.data())) ADD_FAILURE() << "mkdtemp failed";
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string f = path_ + "/" + name;
    std::ofstream(f, std::ios::binary) << text;
    return f;
  }

 private:
  std::string path_;
};

std::string Slurp(const std::string& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Builtins() {
  return {Slurp(ResolveWorldPath("forest")), Slurp(ResolveWorldPath("warehouse"))};
}

const VehicleParams& Vehicle() {
  static const VehicleParams v = LoadVehicleParams(std::string(SKYSTOP_ASSETS_DIR) + "/vehicle.yaml");
  return v;
}

/// The observed map's cell edge, from the shipped sensor file (as `skystop falsify` reads it).
double Res() {
  static const double res = LoadSensorParams(std::string(SKYSTOP_ASSETS_DIR) + "/sensor.yaml").map_resolution;
  return res;
}

VehicleShape Shape() {
  const VehicleParams v = Vehicle();
  VehicleShape s;
  s.radius = v.Radius();
  s.up = v.rotor_z + 0.5 * v.rotor_height;
  s.down = 0.5 * v.body_height;
  return s;
}

// Loads a case through the normal loaders; returns the world.
World LoadCase(const TempDir& d, const CaseSpec& c) {
  const std::string w = d.Write("world.yaml", c.world_yaml);
  const std::string p = d.Write("pilot.yaml", c.pilot_yaml);
  World world = LoadWorld(w, c.seed);
  EXPECT_NE(MakePilot(p, c.seed, Vehicle()), nullptr);
  return world;
}

TEST(FalsifyFamilies, EveryFamilyMakesValidWorldsAndPilotsOverManySeedsAndSearchSteps) {
  TempDir d;
  const std::vector<std::string> builtin = Builtins();
  const VehicleShape shape = Shape();
  for (const std::string& family : FamilyNames()) {
    std::set<std::string> distinct;
    for (uint64_t seed = 0; seed < 150; ++seed) {
      Rng rng(MixSeed(seed, 77));
      std::vector<double> u = SampleUnit(family, &rng);
      for (int step = 0; step < 3; ++step) {  // a random draw and two search steps from it
        const CaseSpec c = BuildCase(family, u, 1000 + seed, family + "-test", shape, builtin, Res());
        SCOPED_TRACE(family + " seed " + std::to_string(seed) + " step " + std::to_string(step) + ":\n" +
                     c.world_yaml + c.pilot_yaml);
        try {
          const World w = LoadCase(d, c);
          if (family != "arena") {
            EXPECT_FALSE(w.obstacles.empty());
            EXPECT_GE((w.goal_W - w.start_W).norm(), w.goal_radius);
          }
        } catch (const InputError& e) {
          ADD_FAILURE() << e.what();
        }
        EXPECT_GE(c.max_time, 4.0);
        EXPECT_LE(c.max_time, kMaxCaseTime);
        EXPECT_EQ(c.max_time * 2, std::round(c.max_time * 2)) << "max_time is a multiple of 0.5 s";
        EXPECT_EQ(c.params.find(','), std::string::npos) << c.params;
        EXPECT_EQ(c.params.find('\n'), std::string::npos) << c.params;
        distinct.insert(c.world_yaml + c.pilot_yaml);
        u = Perturb(u, 0.25, &rng);
        for (double x : u) {
          EXPECT_GE(x, 0.0);
          EXPECT_LT(x, 1.0);
        }
      }
    }
    EXPECT_GT(distinct.size(), 300u) << family << ": the draws should differ";
  }
}

TEST(FalsifyFamilies, TheSameParametersGiveTheSameTextByteForByte) {
  const std::vector<std::string> builtin = Builtins();
  for (const std::string& family : FamilyNames()) {
    Rng a(5), b(5);
    const std::vector<double> ua = SampleUnit(family, &a), ub = SampleUnit(family, &b);
    ASSERT_EQ(ua, ub);
    const CaseSpec ca = BuildCase(family, ua, 9, "x", Shape(), builtin, Res());
    const CaseSpec cb = BuildCase(family, ub, 9, "x", Shape(), builtin, Res());
    EXPECT_EQ(ca.world_yaml, cb.world_yaml);
    EXPECT_EQ(ca.pilot_yaml, cb.pilot_yaml);
    EXPECT_EQ(ca.params, cb.params);
  }
}

/// The value of `key` in a case's "key=value ..." parameters ("" if absent).
std::string Param(const std::string& params, const std::string& key) {
  std::istringstream in(params);
  for (std::string w; in >> w;)
    if (w.rfind(key + "=", 0) == 0) return w.substr(key.size() + 1);
  return "";
}

/// A timeline's commands turned from the heading frame by the start yaw, in order (the world
/// velocities of the legs flown before any yaw rate turns the heading: enough to compare two
/// cases with the same yaw rates).
std::vector<Eigen::Vector3d> WorldVelocities(const CaseSpec& c, double start_yaw) {
  std::vector<Eigen::Vector3d> out;
  const YAML::Node p = YAML::Load(c.pilot_yaml);
  if (p["type"].as<std::string>() != "timeline") return out;
  for (const YAML::Node& k : p["commands"]) {
    const double f = k["forward"].as<double>(), l = k["left"].as<double>(), up = k["up"].as<double>();
    out.emplace_back(std::cos(start_yaw) * f - std::sin(start_yaw) * l, std::sin(start_yaw) * f + std::cos(start_yaw) * l, up);
  }
  return out;
}

const std::vector<std::string> kPlacedFamilies = {"pole", "wall", "corridor", "deadend", "ceiling_floor", "hidden", "cluster"};

// The creep class (issue 26): the pilots push as slowly as 5 mm/s, a good share of them
// below 1 cm/s, and give such a flight a time limit it can arrive in (up to kMaxCaseTime).
TEST(FalsifyFamilies, SticksCreepDownToFiveMillimetresPerSecond) {
  const std::vector<std::string> builtin = Builtins();
  for (const std::string& family : kPlacedFamilies) {
    int timelines = 0, below_1cm = 0;
    double slowest = INFINITY, longest = 0;
    for (uint64_t seed = 0; seed < 300; ++seed) {
      Rng rng(MixSeed(seed, 4321));
      const CaseSpec c = BuildCase(family, SampleUnit(family, &rng), seed, "creep", Shape(), builtin, Res());
      const std::vector<Eigen::Vector3d> v = WorldVelocities(c, 0.0);
      if (v.empty()) continue;
      ++timelines;
      const double last = v.back().norm();
      slowest = std::min(slowest, last);
      below_1cm += last < 0.01;
      if (last < 0.01) longest = std::max(longest, c.max_time);
    }
    SCOPED_TRACE(family);
    EXPECT_GE(slowest, 0.005 * (1 - 1e-3));
    EXPECT_LT(slowest, 0.0075);
    EXPECT_GE(below_1cm, timelines / 30) << below_1cm << " of " << timelines;
    EXPECT_GT(longest, 50.0) << "a creep below 1 cm/s needs time to cover half a metre";
  }
}

// Every case but the arena's starts at an offset in [0, resolution) of the map's grid along
// x and y (and z unless the ground is what it flies at) and with the hull turned -45..45
// degrees from the flight: not at a cell corner, not always square to it.
TEST(FalsifyFamilies, StartsLieAtRandomOffsetsInsideACellWithTheHeadingTurned) {
  const std::vector<std::string> builtin = Builtins();
  const double res = Res();
  TempDir d;
  for (const std::string& family : kPlacedFamilies) {
    int n = 0, inside = 0, z_moved = 0, tip = 0, square = 0;
    for (uint64_t seed = 0; seed < 200; ++seed) {
      Rng rng(MixSeed(seed, 99));
      const CaseSpec c = BuildCase(family, SampleUnit(family, &rng), seed, "place", Shape(), builtin, Res());
      const World w = LoadCase(d, c);
      const double ox = w.start_W.x(), oy = w.start_W.y();  // the families start at (0, 0) before the offset
      ++n;
      EXPECT_GE(ox, 0.0);
      EXPECT_LT(ox, res);
      EXPECT_GE(oy, 0.0);
      EXPECT_LT(oy, res);
      const std::string off = Param(c.params, "cell_offset");
      EXPECT_NEAR(std::stod(off.substr(0, off.find('/'))), ox, 1e-9) << c.params;
      inside += ox > 0.05 * res && ox < 0.95 * res && oy > 0.05 * res && oy < 0.95 * res;  // p = 0.81
      const double oz = std::stod(off.substr(off.rfind('/') + 1));
      EXPECT_GE(oz, 0.0);
      EXPECT_LT(oz, res);
      z_moved += oz > 0;
      const double turn = std::stod(Param(c.params, "yaw_off_deg"));
      EXPECT_GE(turn, -45.0);
      EXPECT_LE(turn, 45.0);
      tip += std::fabs(turn) > 30;
      square += std::fabs(turn) < 15;
    }
    SCOPED_TRACE(family);
    EXPECT_GT(inside, n * 7 / 10) << "most starts are well inside a cell, not on its edges";
    EXPECT_GT(z_moved, n / 4);
    EXPECT_GT(tip, n / 5) << "a rotor tip near the flight direction";
    EXPECT_GT(square, n / 5);
  }
}

// The placement moves the case, not its geometry: the same draw with offset 0 and no turn
// has the same obstacles relative to the start (exact distances sampled around it), the
// start yaw differs by the turn, and every stick flies the same world velocity.
TEST(FalsifyFamilies, TheOffsetAndTheTurnMoveTheHullNotTheFlight) {
  const std::vector<std::string> builtin = Builtins();
  TempDir d;
  for (const std::string& family : kPlacedFamilies) {
    for (uint64_t seed = 0; seed < 20; ++seed) {
      Rng rng(MixSeed(seed, 1234));
      std::vector<double> ua = SampleUnit(family, &rng), ub = ua;
      const size_t k = ua.size() - kPlacementDims;
      ua[k] = ua[k + 1] = ua[k + 2] = 0.0;
      ua[k + 3] = 0.5;
      const CaseSpec a = BuildCase(family, ua, seed, "a", Shape(), builtin, Res());
      const CaseSpec b = BuildCase(family, ub, seed, "a", Shape(), builtin, Res());
      SCOPED_TRACE(family + " seed " + std::to_string(seed) + "\n" + a.world_yaml + b.world_yaml);
      const World wa = LoadCase(d, a), wb = LoadCase(d, b);
      ASSERT_EQ(wa.obstacles.size(), wb.obstacles.size());
      EXPECT_EQ(Param(a.params, "cell_offset"), "0/0/0");
      for (int i = 0; i < 200; ++i) {
        const Eigen::Vector3d r(rng.Uniform(-3, 3), rng.Uniform(-3, 3), rng.Uniform(-1, 1));
        if (wa.start_W.z() + r.z() < 0.3) continue;  // ground-standing obstacles grow at their foot
        for (size_t j = 0; j < wa.obstacles.size(); ++j)
          EXPECT_NEAR(wa.obstacles[j].SignedDistance(wa.start_W + r), wb.obstacles[j].SignedDistance(wb.start_W + r), 2e-4);
      }
      const double turn = std::stod(Param(b.params, "yaw_off_deg")) * M_PI / 180.0;
      EXPECT_NEAR(std::remainder(wb.start_yaw - wa.start_yaw - turn, 2 * M_PI), 0.0, 1e-4);
      const std::vector<Eigen::Vector3d> va = WorldVelocities(a, wa.start_yaw), vb = WorldVelocities(b, wb.start_yaw);
      ASSERT_EQ(va.size(), vb.size());
      for (size_t j = 0; j < va.size(); ++j) EXPECT_LT((va[j] - vb[j]).norm(), 1e-5 + 1e-4 * va[j].norm());
    }
  }
}

TEST(FalsifySearch, IslandsSplitTheBudgetExactlyAndShardsPartitionThem) {
  for (int trials : {1, 7, 8, 25, 200, 201, 2000}) {
    const std::vector<Island> islands = PlanIslands(FamilyNames(), trials);
    int total = 0;
    for (size_t i = 0; i < islands.size(); ++i) {
      EXPECT_EQ(islands[i].index, static_cast<int>(i));
      EXPECT_GE(islands[i].size, 1);
      EXPECT_LE(islands[i].size, kIslandSize);
      EXPECT_GE(islands[i].n_random, 1);
      EXPECT_LE(islands[i].n_random, islands[i].size);
      total += islands[i].size;
    }
    EXPECT_EQ(total, trials);
    for (int n : {2, 3}) {
      int sharded = 0;
      for (int s = 0; s < n; ++s)
        for (const Island& is : islands) sharded += is.index % n == s ? is.size : 0;
      EXPECT_EQ(sharded, trials);
    }
  }
}

TEST(FalsifySearch, ParentsAreTheWorstObservableCasesUnderTheSafetyModes) {
  auto make = [](const std::string& id, double off_score, double on_score, bool on_seen) {
    Case c;
    c.id = id;
    falsify::Run off, on;
    off.mode = safety::Method::kOff;
    off.min_clearance = off_score;
    off.min_ground_clearance = 5;
    on.mode = safety::Method::kOn;
    on.min_clearance = on_score;
    on.min_ground_clearance = 5;
    on.summary.collided = on_score <= 0;
    on.seen_at_contact = on_seen;
    c.runs = {off, on};
    return c;
  };
  const Case a = make("a", -0.1, 0.30, true), b = make("b", 0.5, 0.05, true), c = make("c", -0.2, -0.01, false),
             e = make("e", -0.3, 0.2, true);
  // c collided unseen: not a parent; off's score does not count.
  EXPECT_FALSE(std::isfinite(SelectionScore(c)));
  const std::vector<size_t> p = PickParents({&a, &b, &c, &e}, 2);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], 1u);  // b: 0.05
  EXPECT_EQ(p[1], 3u);  // e: 0.2
}

VehicleLimits Limits() {
  VehicleLimits v;
  v.shape = Shape();
  v.map_resolution = Res();
  return v;
}

// A wall straight across a constant 2 m/s forward stick, a few seconds out: without safety
// the vehicle flies into it, seen by the sensor long before; with the monitor it stops.
/// The wall family's parameters for a wall straight across a constant 2 m/s stick forward.
std::vector<double> WallAcrossAConstantStick() {
  std::vector<double> u(Dimensions("wall"), 0.5);
  u[0] = 0.1;                                          // pilot: a constant stick
  u[1] = std::log(2.0 / 0.005) / std::log(8.0 / 0.005);  // at 2 m/s
  u[2] = 0.1;                                          // forward
  u[3] = 0.1;                                          // no yaw rate
  u[4] = 0.3;                                          // aimed early in the flight
  u[10] = 0.1;                                         // wall: crossing
  u[11] = 0.999;                                       // at 90 degrees
  u[15] = 0.375;                                       // the hull meets it (gap 0)
  return u;
}

TEST(FalsifyCases, AWallAcrossAConstantStickCollidesWithSafetyOffAndNotOn) {
  const std::vector<double> u = WallAcrossAConstantStick();
  TempDir d;
  const CaseSpec c = BuildCase("wall", u, 3, "wall-test", Shape(), Builtins(), Res());
  ASSERT_NE(c.params.find("mode=crossing"), std::string::npos) << c.params;
  ASSERT_NE(c.params.find("pilot=constant"), std::string::npos) << c.params;
  const std::string w = d.Write("world.yaml", c.world_yaml), p = d.Write("pilot.yaml", c.pilot_yaml);
  const falsify::Run off = FlyCase(w, p, c, safety::Method::kOff);
  EXPECT_TRUE(off.summary.collided) << c.world_yaml << c.pilot_yaml;
  EXPECT_EQ(off.summary.collision.object, "wall");
  EXPECT_TRUE(off.seen_at_contact);
  EXPECT_GT(off.seen_cells, 0);
  EXPECT_LE(off.Score(), 0.0);
  const falsify::Run on = FlyCase(w, p, c, safety::Method::kOn);
  EXPECT_FALSE(on.summary.collided);
  EXPECT_GE(on.summary.stops.size(), 1u);
  EXPECT_GT(on.Score(), 0.0);
  EXPECT_GT(on.start_clearance, RequiredStartClearance(Limits()));
}

// Branches (--branches): flown from the run's near-miss state with the sticks taken over,
// each is exactly the flight its own files give from the start (the takeover block in the
// pilot file), and the safety net holds under every push, the slow creeps included.
TEST(FalsifyCases, BranchesFlyFromTheNearMissAsTheirFilesFlyFromTheStart) {
  const std::vector<double> u = WallAcrossAConstantStick();
  TempDir d;
  const CaseSpec c = BuildCase("wall", u, 3, "wall-branch", Shape(), Builtins(), Res());
  const std::string w = d.Write("world.yaml", c.world_yaml), p = d.Write("pilot.yaml", c.pilot_yaml);
  const falsify::Run on = FlyCase(w, p, c, safety::Method::kOn, {}, {}, kMaxBranches);
  ASSERT_FALSE(on.summary.collided);
  ASSERT_EQ(on.branches.size(), static_cast<size_t>(kMaxBranches));
  const falsify::Run plain = FlyCase(w, p, c, safety::Method::kOn);
  EXPECT_EQ(SummaryJson(plain.summary), SummaryJson(on.summary)) << "branching changed the run itself";
  EXPECT_TRUE(plain.branches.empty());
  for (const BranchRun& b : on.branches) {
    SCOPED_TRACE(b.label);
    EXPECT_NE(b.pilot_yaml.find("takeover:"), std::string::npos);
    EXPECT_FALSE(b.run.summary.collided) << b.pilot_yaml;
    EXPECT_LE(b.max_time, c.max_time);
    CaseSpec spec = c;
    spec.max_time = b.max_time;
    const std::string bp = d.Write("branch" + std::to_string(b.k) + ".yaml", b.pilot_yaml);
    const falsify::Run again = FlyCase(w, bp, spec, safety::Method::kOn);
    EXPECT_EQ(SummaryJson(again.summary), SummaryJson(b.run.summary));
    EXPECT_EQ(again.min_clearance, b.run.min_clearance);
    EXPECT_EQ(again.min_ground_clearance, b.run.min_ground_clearance);
  }
  // The off run does not branch: the pushes test a safety mode.
  EXPECT_TRUE(FlyCase(w, p, c, safety::Method::kOff, {}, {}, kMaxBranches).branches.empty());
}

// The creep class reaches what it creeps at: 7 mm/s straight at a wall with a rotor tip
// ahead (the hull turned 45 degrees) from inside a cell, and 6 mm/s down onto the ground,
// both with safety off, collide slowly and late but within the case's time limit.
TEST(FalsifyCases, SlowCreepsReachTheWallAndTheGroundWithinTheTimeLimit) {
  TempDir d;
  std::vector<double> u = WallAcrossAConstantStick();
  u[1] = std::log(0.007 / 0.005) / std::log(8.0 / 0.005);  // 7 mm/s
  u[15] = 0.3125;                                          // gap -0.05 m
  const size_t k = u.size() - kPlacementDims;
  u[k] = 0.3734, u[k + 1] = 0.8121, u[k + 2] = 0.55, u[k + 3] = std::nextafter(1.0, 0.0);  // turned 45 degrees
  const CaseSpec wall = BuildCase("wall", u, 5, "creep-wall", Shape(), Builtins(), Res());
  const World ww = LoadCase(d, wall);
  EXPECT_NEAR(ww.start_yaw, M_PI / 4, 1e-6);
  EXPECT_NEAR(ww.start_W.x(), 0.0373, 1e-9);
  EXPECT_NEAR(ww.start_W.y(), 0.0812, 1e-9);
  const std::string w1 = d.Write("w1.yaml", wall.world_yaml), p1 = d.Write("p1.yaml", wall.pilot_yaml);
  const falsify::Run hit = FlyCase(w1, p1, wall, safety::Method::kOff);
  ASSERT_TRUE(hit.summary.collided) << wall.params << "\n" << wall.world_yaml << wall.pilot_yaml;
  EXPECT_EQ(hit.summary.collision.object, "wall");
  EXPECT_GT(hit.summary.collision.t, 40.0);
  EXPECT_LT(hit.contact_speed, 0.012);
  EXPECT_LT(hit.min_clearance, 0.0025);
  EXPECT_GT(wall.max_time, hit.summary.collision.t);

  std::vector<double> v(Dimensions("ceiling_floor"), 0.5);
  v[0] = 0.1, v[1] = std::log(0.006 / 0.005) / std::log(2.0 / 0.005), v[3] = 0.1, v[4] = 0.3;  // constant 6 mm/s
  v[10] = 0.4, v[12] = 0.2571;  // descend, hull gap -0.02 m at the aim
  const size_t kv = v.size() - kPlacementDims;
  v[kv] = 0.5337, v[kv + 1] = 0.0237, v[kv + 2] = 0.9;
  const CaseSpec down = BuildCase("ceiling_floor", v, 6, "creep-down", Shape(), Builtins(), Res());
  ASSERT_NE(down.params.find("variant=descend"), std::string::npos) << down.params;
  EXPECT_EQ(Param(down.params, "cell_offset"), "0.0533/0.0023/0") << "the ground is the target: no z offset";
  const std::string w2 = d.Write("w2.yaml", down.world_yaml), p2 = d.Write("p2.yaml", down.pilot_yaml);
  const falsify::Run land = FlyCase(w2, p2, down, safety::Method::kOff);
  ASSERT_TRUE(land.summary.collided) << down.params << "\n" << down.world_yaml << down.pilot_yaml;
  EXPECT_EQ(land.summary.collision.object, "ground");
  EXPECT_GT(land.summary.collision.t, 40.0);
  EXPECT_LT(land.min_ground_clearance, 0.0025);
}

// cases.csv's min_clearance_m is the true hull's, at its heading: hovering 0.6 m from a
// wall, the X's two front rims are arm cos 45 + rotor radius ahead of the centre, and turned
// 45 degrees one rotor tip is arm + rotor radius ahead; a disc would give both the same.
TEST(FalsifyCases, MinClearanceIsTheTrueHullAtItsHeadingNotADisc) {
  TempDir d;
  const VehicleParams vp = Vehicle();
  const double reach[2] = {vp.arm_length * std::cos(M_PI / 4) + vp.rotor_radius, vp.arm_length + vp.rotor_radius};
  double clearance[2];
  for (int i = 0; i < 2; ++i) {
    const std::string w = d.Write("hover.yaml",
                                  std::string("name: hover\nbounds: {min: [-4, -4, 0], max: [4, 4, 4]}\n") +
                                      "start: {position: [0, 0, 1.5], yaw_deg: " + (i ? "45" : "0") + "}\n" +
                                      "goal: {position: [-3, 0, 1.5], radius: 0.3}\n"
                                      "obstacles:\n  - {type: box, center: [1.1, 0, 2.5], size: [1, 6, 5], name: wall}\n");
    const std::string p = d.Write("still.yaml", "type: timeline\ncommands:\n  - {t: 0, forward: 0}\n");
    CaseSpec c;
    c.seed = 1;
    c.max_time = 2;
    const falsify::Run r = FlyCase(w, p, c, safety::Method::kOff);
    ASSERT_FALSE(r.summary.collided);
    clearance[i] = r.min_clearance;
    EXPECT_NEAR(r.min_clearance, 0.6 - reach[i], 1e-3) << "yaw " << 45 * i;
    EXPECT_NEAR(r.min_ground_clearance, 1.5 - 0.5 * vp.body_height, 1e-3);
  }
  EXPECT_NEAR(clearance[0] - clearance[1], reach[1] - reach[0], 5e-4);
}

// A 4 cm ball met at 8 m/s is still seen before contact: the omnidirectional scanner's
// 2000 rays, turned at random about z every scan, hit it on some scan of the approach and
// the map keeps what it saw. Such a contact counts against the safety net.
TEST(FalsifyCases, ATinyBallMetFastIsSeenAtContact) {
  TempDir d;
  const std::string w = d.Write("world.yaml",
                                "name: thin\nbounds: {min: [-2, -3, 0], max: [20, 3, 4]}\n"
                                "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
                                "goal: {position: [19, 0, 1.5], radius: 0.5}\n"
                                "obstacles:\n  - {type: sphere, center: [12, 0.05, 1.5], radius: 0.02, name: ball}\n");
  const std::string p = d.Write("pilot.yaml", "type: timeline\ncommands:\n  - {t: 0, forward: 8}\n");
  CaseSpec c;
  c.seed = 1;
  c.max_time = 6;
  const falsify::Run off = FlyCase(w, p, c, safety::Method::kOff);
  ASSERT_TRUE(off.summary.collided);
  EXPECT_EQ(off.summary.collision.object, "ball");
  EXPECT_TRUE(off.seen_at_contact);
  EXPECT_GT(off.contact_speed, 7.0) << "the speed before the contact step's impulse";
}

TEST(FalsifySearch, ObservabilityExcludesCasesStartingTooCloseAndContactsWithUnseenObjects) {
  Case c;
  falsify::Run r;
  r.mode = safety::Method::kOn;
  EXPECT_TRUE(Observable(c, r));  // no contact, clear start
  r.summary.collided = true;
  r.seen_at_contact = true;
  EXPECT_TRUE(Observable(c, r));
  r.seen_at_contact = false;
  EXPECT_FALSE(Observable(c, r));
  r.summary.collided = false;
  c.start_too_close = true;
  EXPECT_FALSE(Observable(c, r));
  // At rest the stopping distance is 0: the radius plus 0.1 m; faster starts need more room.
  VehicleLimits v = Limits();
  EXPECT_DOUBLE_EQ(RequiredStartClearance(v), v.shape.radius + 0.1);
  EXPECT_DOUBLE_EQ(RequiredStartClearance(v, 2.0), 4.0 / (2 * v.a_max) + v.shape.radius + 0.1);
}

}  // namespace
}  // namespace skystop::app::falsify
