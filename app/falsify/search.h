#pragma once
// `skystop falsify`'s campaign: which cases it flies (islands of random samples, then a
// local search near each island's worst cases), how one case is flown in process, and how
// a run counts against the safety net (observability).
//
// The budget of --trials cases is split evenly over the families, and each family's share
// into islands of at most kIslandSize cases. An island first flies round(70 %) of its cases
// drawn at random from the family, then spends the rest in rounds of kChildrenPerRound: the
// island's worst cases so far (lowest robustness score under the safety modes) each get one
// child, a Gaussian step in the family's parameter cube with a step size that halves every
// round; children join the island and can be picked in later rounds (an elitist local
// search: improvements are kept). An island depends on nothing outside it, so shards (whole
// islands) and --jobs change nothing in the results.

#include "app/falsify/families.h"
#include "engine/trial.h"

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace skystop::app::falsify {

constexpr int kIslandSize = 25;
constexpr double kRandomShare = 0.7;
constexpr int kChildrenPerRound = 3;
constexpr int kMaxTimesParent = 2;
constexpr double kFirstStep = 0.25;  ///< step size (unit-cube sigma) of the first search round

/// A share of one family's budget, searched on its own.
struct Island {
  int index = 0;  ///< global: the shard unit (index mod N == I)
  std::string family;
  int size = 0, n_random = 0;
};

/// Splits `trials` cases over `families` (in the given order) and into islands.
std::vector<Island> PlanIslands(const std::vector<std::string>& families, int trials);

/// What the observability rules and the score need to know about the vehicle.
struct VehicleLimits {
  VehicleShape shape;
  double a_max = 10.0;            ///< the safety module's braking bound (m/s^2)
  double map_resolution = 0.1;    ///< the observed map's cell edge (sensor.map_resolution, m)
};

/// The hull clearance a case must start with to count: the stopping distance at the start
/// speed (the vehicle starts at rest: 0) plus the vehicle radius plus 0.1 m.
double RequiredStartClearance(const VehicleLimits& v, double start_speed = 0.0);

struct Run;

/// A branch of a run (`--branches K`): the state the run was in `kBranchLead` seconds before
/// its closest approach to an obstacle (the latest state saved every kBranchPeriod seconds
/// before that), restored, and flown on with the sticks taken over by a constant push at
/// that obstacle (or past it). Written down as the case's pilot file plus a `takeover`
/// block, so that `skystop run` flies it from zero exactly as the branch flew from the
/// saved state.
struct BranchRun;

/// Branches a run can have, in order (`--branches K` flies the first K).
constexpr int kMaxBranches = 6;
constexpr double kBranchLead = 1.0;    ///< s before the closest approach
constexpr double kBranchPeriod = 0.2;  ///< s between the states kept while flying
constexpr double kBranchHorizon = 5.0; ///< s a branch flies after the takeover (then rounded up to 0.5 s)

/// One case flown under one safety mode.
struct Run {
  safety::Method mode = safety::Method::kOff;
  TrialSummary summary;
  /// min over the steps of the distance from the true hull (body and rotor discs at the
  /// vehicle's attitude, engine/hull_clearance.h) to the true obstacles, ground excluded (m;
  /// negative: overlapping; NaN: no obstacles)
  double min_clearance = NAN;
  double min_ground_clearance = NAN;  ///< min over the steps of the hull's lowest point's height (m)
  double start_clearance = NAN;       ///< hull clearance at the start, ground included (m)
  double contact_speed = 0;           ///< m/s at the start of the step of first contact
  bool seen_at_contact = true;        ///< collided: occupied cells of the object near the contact
  int seen_cells = 0;                 ///< how many
  double Score() const;               ///< robustness: min of both clearances; <= 0 on contact
  std::vector<BranchRun> branches;    ///< flown from this run's near-miss state (modes other than off)
};

struct BranchRun {
  int k = 0;               ///< which of the kMaxBranches pushes
  std::string label;       ///< "at=6.250 push=1.00 angle=0" (cases.csv's params)
  std::string pilot_yaml;  ///< the case's pilot file plus its takeover block
  double max_time = 0;     ///< its --max-time: the case's, or kBranchHorizon after the takeover
  Run run;
};

/// Flies the case whose files are at world_path / pilot_path under `mode`, step by step, as
/// `skystop run` would. `clock_us` (may be empty) times the stop plans (plan_time_us only).
/// With `branches` > 0 and a mode other than off, a run that did not collide also flies
/// its first `branches` branches (their pilot files are written beside pilot_path).
Run FlyCase(const std::string& world_path, const std::string& pilot_path, const CaseSpec& spec,
            safety::Method mode, std::function<long()> clock_us = {},
            const Overrides& overrides = {}, int branches = 0);

/// The hull clearance at the start, ground included (m).
double StartClearance(const World& w, double radius);

/// One case of the campaign with its runs.
struct Case {
  std::string id;      ///< "<family>-<island>-<slot>"
  Island island;
  int slot = 0;
  int round = -1;      ///< -1: random sample; else the search round that made it
  std::string parent;  ///< id of the case it was perturbed from ("" for random samples)
  CaseSpec spec;
  double start_clearance = NAN;
  bool start_too_close = false;
  std::vector<Run> runs;  ///< one per mode, in mode order
  int times_parent = 0;
  std::string branch;     ///< a branch (cases.csv's `branch` column): its label; "" for a case
};

/// The branch `b` of case c's run r as a case of its own: id "<case>-b<k>", its parent the
/// case, its one run b.run, its pilot file b.pilot_yaml.
Case BranchCase(const Case& c, const BranchRun& b);

/// "pole-0003-07".
std::string CaseId(const Island& island, int slot);

/// Does run r count against the safety net? False when the case started too close, or the
/// run collided with an object the map had not observed near the contact point.
bool Observable(const Case& c, const Run& r);

/// The search's objective for a case: the lowest score over its runs under modes other
/// than off (all modes when off is the only one), counting only observable runs; +inf when
/// none counts.
double SelectionScore(const Case& c);

/// The cases (indices into `island_cases`) that get a child this round, worst first.
std::vector<size_t> PickParents(const std::vector<const Case*>& island_cases, int k);

/// The trial seed of a random case, and the seed of its parameter draw.
uint64_t CaseSeed(uint64_t campaign_seed, const Island& island, int slot);

}  // namespace skystop::app::falsify
