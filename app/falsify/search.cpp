#include "app/falsify/search.h"

#include "engine/errors.h"
#include "engine/hull_clearance.h"
#include "engine/param_table.h"
#include "safety/random.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <memory>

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

/// The flight's record that a run's figures are made from: the least clearance of the true
/// hull (at the vehicle's attitude) to the obstacles and to the ground, over every step.
struct FlightTrack {
  const HullClearance* hull = nullptr;
  double min_clearance = INFINITY, min_ground = INFINITY;  ///< m, so far
  double speed_before = 0;
  void Start(const Trial& t) { Observe(t); }
  void Step(Trial* t) {
    speed_before = t->body().v_W.norm();  // the contact step's impulse changes the speed
    t->Step();
    Observe(*t);
  }

 private:
  void Observe(const Trial& t) {
    const BodyState& b = t.body();
    // Only a step that can beat the minimum is measured exactly (the cutoff).
    min_clearance = std::min(min_clearance, hull->ToObstacles(b.p_W, b.q_WB, min_clearance));
    min_ground = std::min(min_ground, hull->ToGround(b.p_W, b.q_WB));
  }
};

Run Conclude(const Trial& trial, safety::Method mode, const FlightTrack& f) {
  Run r;
  r.mode = mode;
  r.summary = trial.Summary();
  const double radius = trial.config().vehicle.Radius();
  r.min_clearance = r.summary.has_obstacles ? f.min_clearance : NAN;
  r.min_ground_clearance = f.min_ground;
  r.start_clearance = StartClearance(trial.world(), radius);
  if (r.summary.collided) {
    // The map as it stood at the step of contact: was the object observed there?
    r.contact_speed = f.speed_before;
    r.seen_cells = CellsOfObjectNear(trial, r.summary.collision.p_W, radius + 0.2, r.summary.collision.object);
    r.seen_at_contact = r.seen_cells > 0;
  }
  return r;
}

/// Keeps the states a branch may start from: one every kBranchPeriod s over the last few
/// seconds, and the one kBranchLead s before the closest approach so far.
class NearMissTracker {
 public:
  struct Kept {
    std::shared_ptr<TrialState> state;  ///< (never changed once kept but when recycled unshared)
    FlightTrack track;                  ///< the flight's record up to the state
    Eigen::Vector3d near_p_W = Eigen::Vector3d::Zero();  ///< where the closest approach was
  };
  void Observe(const Trial& trial, const FlightTrack& f) {
    const long every = std::max(1L, std::lround(kBranchPeriod / trial.dt()));
    if (steps_++ % every == 0) {
      const size_t keep = static_cast<size_t>(std::ceil(2 * kBranchLead / kBranchPeriod)) + 2;
      if (ring_.size() >= keep && ring_.front().state.use_count() == 1) {
        // The oldest, not the branch point: its buffers take the new state (no allocation).
        ring_.push_back(std::move(ring_.front()));
        ring_.pop_front();
        trial.SaveTo(ring_.back().state.get());
        ring_.back().track = f;
      } else {
        ring_.push_back({std::make_shared<TrialState>(trial.Save()), f, Eigen::Vector3d::Zero()});
        if (ring_.size() > keep) ring_.pop_front();
      }
    }
    const double d = trial.Summary().min_obstacle_distance_m;
    if (!(d < best_d_) || ring_.empty()) return;
    best_d_ = d;
    // The latest kept state at least kBranchLead before now (the earliest when none is).
    const Kept* pick = &ring_.front();
    for (const Kept& k : ring_)
      if (k.state->t <= trial.t() - kBranchLead + 1e-9) pick = &k;
    best_ = *pick;
    best_.near_p_W = trial.body().p_W;
  }
  /// Null when the flight never came near an obstacle.
  const Kept* best() const { return best_.state ? &best_ : nullptr; }

 private:
  std::deque<Kept> ring_;
  Kept best_;
  double best_d_ = std::numeric_limits<double>::infinity();
  long steps_ = 0;
};

/// Push k of the branches: speed (m/s; <= 0: full stick) and the angle off the direction
/// at the obstacle (deg).
struct Push {
  double speed, angle_deg;
};
constexpr Push kPushes[kMaxBranches] = {{0.3, 0}, {1.0, 0}, {-1, 0}, {1.0, 60}, {1.0, -60}, {0.1, 0}};

/// The pilot file of branch k: the case's, taking the sticks over at the kept state's time
/// with a constant push towards the obstacle nearest the closest approach.
BranchRun PlanBranch(const Trial& trial, const NearMissTracker::Kept& kept, const Obstacle& o,
                     const std::string& pilot_yaml, int k) {
  const TrialState& s = *kept.state;
  // Towards the obstacle from the kept position: minus the gradient of its distance.
  const Eigen::Vector3d p = s.body.p_W;
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h[i] = 1e-4;
    g[i] = (o.SignedDistance(p + h) - o.SignedDistance(p - h)) / 2e-4;
  }
  Eigen::Vector2d u(-g.x(), -g.y());
  if (u.norm() < 1e-9) u = Eigen::Vector2d(std::cos(s.vstate.yaw), std::sin(s.vstate.yaw));
  u.normalize();
  const Push& push = kPushes[k];
  const double a = push.angle_deg * M_PI / 180.0;
  u = Eigen::Vector2d(std::cos(a) * u.x() - std::sin(a) * u.y(), std::sin(a) * u.x() + std::cos(a) * u.y());
  const double speed = push.speed > 0 ? push.speed : trial.config().vehicle.teleop.forward_speed;
  const double cy = std::cos(s.vstate.yaw), sy = std::sin(s.vstate.yaw);
  const double forward = speed * (cy * u.x() + sy * u.y()), left = speed * (-sy * u.x() + cy * u.y());
  char buf[256];
  std::snprintf(buf, sizeof buf, "takeover:\n  at: %.6f\n  commands:\n    - {t: %.6f, forward: %.4f, left: %.4f}\n",
                s.t, s.t, forward, left);
  BranchRun b;
  b.k = k;
  b.pilot_yaml = pilot_yaml + (pilot_yaml.empty() || pilot_yaml.back() == '\n' ? "" : "\n") + buf;
  std::snprintf(buf, sizeof buf, "at=%.3f push=%.2f angle=%.0f", s.t, speed, push.angle_deg);
  b.label = buf;
  return b;
}

}  // namespace

Run FlyCase(const std::string& world_path, const std::string& pilot_path, const CaseSpec& spec,
            safety::Method mode, std::function<long()> clock_us,
            const Overrides& overrides, int branches) {
  const safety::Method method = mode;
  // Exactly what `skystop run --world W --pilot P --safety MODE --seed N --max-time T --set ...` does.
  const TrialConfig cfg = MakeTrialConfig(world_path, pilot_path, method, spec.seed, spec.max_time, overrides);
  Trial trial(cfg, std::move(clock_us));
  const bool branching = branches > 0 && method != safety::Method::kOff && !cfg.world.obstacles.empty();
  const HullClearance hull(trial.world(), trial.config().vehicle);
  FlightTrack track;
  track.hull = &hull;
  track.Start(trial);
  NearMissTracker near;
  while (!trial.Done()) {
    if (branching) near.Observe(trial, track);
    track.Step(&trial);
  }
  Run r = Conclude(trial, mode, track);
  if (!branching || r.summary.collided || near.best() == nullptr) return r;
  const NearMissTracker::Kept kept = *near.best();
  // The obstacle nearest the closest approach, found once for every branch.
  int which = -1;
  WorldIndex(trial.world(), 1.0).NearestDistance(kept.near_p_W, &which);
  SKYSTOP_CHECK(which >= 0);
  const Obstacle& near_obstacle = trial.world().obstacles[static_cast<size_t>(which)];
  for (int k = 0; k < std::min(branches, kMaxBranches); ++k) {
    BranchRun b = PlanBranch(trial, kept, near_obstacle, spec.pilot_yaml, k);
    // The pilot exactly as `skystop run` reads the branch's file.
    const std::string path = pilot_path + "." + MethodName(mode) + ".b" + std::to_string(k) + ".yaml";
    WriteFileAtomic(path, b.pilot_yaml);
    b.max_time = std::min(cfg.max_time, std::ceil((kept.state->t + kBranchHorizon) / 0.5) * 0.5);
    trial.Restore(*kept.state);
    trial.SetMaxTime(b.max_time);
    trial.SetPilot(MakePilot(path, cfg.seed, cfg.vehicle, OverridesOf(cfg.overrides, "operator")));
    FlightTrack f = kept.track;
    while (!trial.Done()) f.Step(&trial);
    b.run = Conclude(trial, mode, f);
    r.branches.push_back(std::move(b));
  }
  return r;
}

Case BranchCase(const Case& c, const BranchRun& b) {
  Case out = c;
  out.id = c.id + "-b" + std::to_string(b.k);
  out.parent = c.id;
  out.spec.pilot_yaml = b.pilot_yaml;
  out.spec.max_time = b.max_time;
  out.spec.params = c.spec.params + " " + b.label;
  out.runs = {b.run};
  out.runs[0].branches.clear();
  out.times_parent = 0;
  out.branch = b.label;
  return out;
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
  for (const Run& r : c.runs) only_off = only_off && r.mode == safety::Method::kOff;
  double best = INFINITY;
  for (const Run& r : c.runs) {
    if (r.mode == safety::Method::kOff && !only_off) continue;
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
