#include "app/falsify/search.h"

#include "engine/errors.h"
#include "engine/random.h"

#include <algorithm>
#include <cstdio>

namespace skystop::app::falsify {

std::vector<Island> PlanIslands(const std::vector<std::string>& families, int trials) {
  std::vector<Island> out;
  const int nf = static_cast<int>(families.size());
  for (int f = 0; f < nf; ++f) {
    const int share = trials / nf + (f < trials % nf ? 1 : 0);
    if (share == 0) continue;
    const int m = (share + kIslandSize - 1) / kIslandSize;
    for (int j = 0; j < m; ++j) {
      Island is;
      is.index = static_cast<int>(out.size());
      is.family = families[f];
      is.size = share / m + (j < share % m ? 1 : 0);
      is.n_random = std::clamp(static_cast<int>(std::lround(kRandomShare * is.size)), 1, is.size);
      out.push_back(is);
    }
  }
  return out;
}

double RequiredStartClearance(const VehicleLimits& v, double start_speed) {
  return start_speed * start_speed / (2.0 * v.a_max) + v.shape.radius + 0.1;
}

double Run::Score() const {
  double s = std::min(std::isfinite(min_clearance) ? min_clearance : INFINITY,
                      std::isfinite(min_ground_clearance) ? min_ground_clearance : INFINITY);
  if (summary.collided) s = std::min(s, 0.0);
  return s;
}

double StartClearance(const World& w, double radius) {
  double d = w.start_W.z();  // the ground
  for (const Obstacle& o : w.obstacles) d = std::min(d, o.SignedDistance(w.start_W));
  return d - radius;
}

namespace {

/// Occupied cells of the observed map near the contact point that belong to the object hit
/// (within 0.15 m of its true surface: a 0.1 m cell's centre is within 0.087 m of the
/// surface point that marked it, plus range noise).
int CellsOfObjectNear(const Trial& trial, const Eigen::Vector3d& p_W, double radius, const std::string& object) {
  std::vector<Eigen::Vector3d> cells;
  trial.map().OccupiedWithin(p_W, radius, &cells);
  const Obstacle* hit = nullptr;
  for (const Obstacle& o : trial.world().obstacles)
    if (o.name == object) hit = &o;
  int n = 0;
  for (const Eigen::Vector3d& c : cells) {
    if (object == "ground") n += c.z() < 0.15;
    else if (hit) n += hit->SignedDistance(c) < 0.15;
    else ++n;  // an object we cannot name: any occupied cell near the contact counts
  }
  return n;
}

}  // namespace

Run FlyCase(const std::string& world_path, const std::string& pilot_path, const CaseSpec& spec,
            const std::string& mode, const VehicleLimits& v, std::function<long()> clock_us,
            const Overrides& overrides) {
  safety::Method method;
  SKYSTOP_CHECK(ParseMethod(mode, &method));
  // Exactly what `skystop run --world W --pilot P --safety MODE --seed N --max-time T --set ...` does.
  const TrialConfig cfg = MakeTrialConfig(world_path, pilot_path, method, spec.seed, spec.max_time, overrides);
  Trial trial(cfg, std::move(clock_us));
  Run r;
  r.mode = mode;
  double min_z = trial.body().p_W.z(), speed_before = 0;
  while (!trial.Done()) {
    speed_before = trial.body().v_W.norm();  // the contact step's impulse changes the speed
    trial.Step();
    min_z = std::min(min_z, trial.body().p_W.z());
  }
  r.summary = trial.Summary();
  const double radius = cfg.vehicle.Radius();
  r.min_clearance = r.summary.has_obstacles ? r.summary.min_obstacle_distance_m - radius : NAN;
  r.min_ground_clearance = min_z - v.body_half_height;
  r.start_clearance = StartClearance(trial.world(), radius);
  if (r.summary.collided) {
    // The map as it stood at the step of contact: was the object observed there?
    r.contact_speed = speed_before;
    r.seen_cells = CellsOfObjectNear(trial, r.summary.collision.p_W, radius + 0.2, r.summary.collision.object);
    r.seen_at_contact = r.seen_cells > 0;
  }
  return r;
}

std::string CaseId(const Island& island, int slot) {
  char b[96];
  std::snprintf(b, sizeof b, "%s-%04d-%02d", island.family.c_str(), island.index, slot);
  return b;
}

bool Observable(const Case& c, const Run& r) {
  if (c.start_too_close) return false;
  return !(r.summary.collided && !r.seen_at_contact);
}

double SelectionScore(const Case& c) {
  bool only_off = true;
  for (const Run& r : c.runs) only_off = only_off && r.mode == "off";
  double best = INFINITY;
  for (const Run& r : c.runs) {
    if (r.mode == "off" && !only_off) continue;
    if (!Observable(c, r)) continue;
    best = std::min(best, r.Score());
  }
  return best;
}

std::vector<size_t> PickParents(const std::vector<const Case*>& cases, int k) {
  std::vector<size_t> order;
  for (size_t i = 0; i < cases.size(); ++i)
    if (std::isfinite(SelectionScore(*cases[i])) && cases[i]->times_parent < kMaxTimesParent) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const double sa = SelectionScore(*cases[a]), sb = SelectionScore(*cases[b]);
    return sa != sb ? sa < sb : cases[a]->id < cases[b]->id;
  });
  if (order.size() > static_cast<size_t>(k)) order.resize(k);
  return order;
}

uint64_t CaseSeed(uint64_t campaign_seed, const Island& island, int slot) {
  return MixSeed(MixSeed(campaign_seed, 0xFA151F7ull + island.index), slot) % 1000000000ull;
}

}  // namespace skystop::app::falsify
