#include "safety/stop_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace skystop::safety {
namespace {

double Inset(const SafetyParams& p) { return p.vehicle_radius + p.collision_margin; }

// Cell size of the plan's obstacle buckets.
double BucketCell(const SafetyParams& p) { return std::max(Inset(p), 0.25); }

}  // namespace

Eigen::Vector3d StopTrajectory::Position(double tau) const {
  return {axis[0].Eval(tau), axis[1].Eval(tau), axis[2].Eval(tau)};
}

Eigen::Vector3d StopTrajectory::Derivative(double tau, int order) const {
  if (order == 0) return Position(tau);
  return {axis[0].Eval(tau, order), axis[1].Eval(tau, order), axis[2].Eval(tau, order)};
}

TrackingReference StopTrajectory::At(double t) const {
  TrackingReference ref;
  const double tau = std::max(0.0, t - t0);
  if (tau < duration) {
    ref.p_W = Position(tau);
    ref.v_W = Derivative(tau, 1);
    ref.a_W = Derivative(tau, 2);
    ref.j_W = Derivative(tau, 3);
  } else {
    ref.p_W = EndPosition();  // at rest (the brake's constant deceleration ends here too)
  }
  if (tau < yaw_duration) {
    ref.yaw = yaw.Eval(tau);
    ref.yaw_rate = yaw.Eval(tau, 1);
  } else {
    ref.yaw = EndYaw();
    ref.yaw_rate = 0.0;
  }
  return ref;
}

bool ThrustFeasible(const SafetyParams& params, const Eigen::Vector3d& a_W) {
  if (a_W.squaredNorm() > params.a_max * params.a_max) return false;
  Eigen::Vector3d f = a_W;
  f.z() += params.gravity;
  if (f.squaredNorm() > params.max_thrust_accel * params.max_thrust_accel) return false;
  if (f.z() < params.min_thrust_accel) return false;
  return f.head<2>().norm() <= f.z() * std::tan(params.max_tilt);
}

bool Feasible(const SafetyParams& params, const StopTrajectory& traj, double* peak_speed) {
  const int n = params.feasibility_samples;
  // Derivative polynomials once, then plain Horner per sample.
  std::array<Polynomial, 3> vel, acc, jerk;
  for (int i = 0; i < 3; ++i) {
    vel[i] = traj.axis[i].Derivative();
    acc[i] = vel[i].Derivative();
    jerk[i] = acc[i].Derivative();
  }
  const double j2max = params.j_max * params.j_max;
  // Coarse to fine (0, top, 2 top, ..., then the odd multiples of top/2, ...): the same
  // n samples, but a violation anywhere is found after a few evaluations.
  int top = 1;
  while (2 * top <= n - 1) top *= 2;
  for (int stride = top; stride >= 1; stride /= 2) {
    const int first = (stride == top) ? 0 : stride;
    const int step = (stride == top) ? stride : 2 * stride;
    for (int s = first; s < n; s += step) {
      const double tau = traj.duration * s / (n - 1);
      const Eigen::Vector3d a(acc[0].Eval(tau), acc[1].Eval(tau), acc[2].Eval(tau));
      if (!ThrustFeasible(params, a)) return false;
      if (j2max > 0.0) {
        const Eigen::Vector3d j(jerk[0].Eval(tau), jerk[1].Eval(tau), jerk[2].Eval(tau));
        if (j.squaredNorm() > j2max) return false;
      }
    }
  }
  double peak2 = 0.0;
  if (peak_speed) {
    for (int s = 0; s < n; ++s) {
      const double tau = traj.duration * s / (n - 1);
      const Eigen::Vector3d v(vel[0].Eval(tau), vel[1].Eval(tau), vel[2].Eval(tau));
      peak2 = std::max(peak2, v.squaredNorm());
    }
  }
  if (peak_speed) *peak_speed = std::sqrt(peak2);
  return true;
}

namespace {
/// The gather radius for a speed (the ball the grid's clearances and the candidates' checks
/// stay in: the grid's corner, plus the clearance cap or the free run, plus a grid spacing).
double GatherRadius(const SafetyParams& p, double speed) {
  const double L = GridHalfExtent(p, speed);
  const double cap = std::max(p.escape_d_reference, Inset(p));
  const double run = p.escape_f_weight > 0.0 ? p.escape_f_reference : 0.0;
  return std::sqrt(2.0 * L * L + p.grid_z_half_extent * p.grid_z_half_extent) +
         std::max(cap, run + Inset(p)) + p.grid_spacing;
}
}  // namespace

StopPlanner::StopPlanner(const SafetyParams& params) : params_(params) {
  // Plans allocate nothing up to these sizes: the largest grid, 100 samples, 16 k obstacle
  // points (a warehouse plan gathers ~9 k) and the buckets of the largest ball (capped at 2^20).
  const double h = std::max(params_.grid_spacing, 1e-3);
  const double nxy = 2.0 * std::floor(params_.grid_extent_max / h) + 1.0;
  const double nz = 2.0 * std::floor(params_.grid_z_half_extent / h) + 1.0;
  const size_t grid = static_cast<size_t>(std::min(nxy * nxy * nz, double(1 << 20)));
  grid_.reserve(grid);
  cost_.reserve(grid);
  samples_.reserve(128);
  verdicts_.reserve(128);
  const double cell = BucketCell(params_);
  const double r = GatherRadius(params_, 1e9);  // the grid's extent is capped: any speed
  const double n = std::ceil(2.0 * r / cell);
  obstacles_.Reserve(1 << 14, static_cast<size_t>(std::min(n * n * n, double(1 << 20))));
}

void StopPlanner::Gather(const VehicleState& state, const MapQuery& map) {
  obstacles_.Build(map, state.p_W, GatherRadius(params_, state.v_W.norm()), BucketCell(params_));
  // A start already near the inset (a stop issued near an obstacle) may not get much
  // closer, rather than must be clear by the inset: every candidate would fail its first
  // samples otherwise. The slack is what the stop unavoidably travels towards it.
  const double inset = Inset(params_);
  const double v = state.v_W.norm();
  const double slack = params_.path_approach + v * v / params_.a_max;
  const double c0 = obstacles_.Clearance(state.p_W, inset + slack);
  required_clearance_ = std::clamp(c0 - slack, 0.0, inset);
}

bool StopPlanner::Solve(double t0, const VehicleState& state, const Eigen::Vector3d& e_W,
                        StopTrajectory* out, double* peak_speed) const {
  const double speed = std::max(state.v_W.norm(), params_.speed_floor);
  const double dist = (e_W - state.p_W).norm();
  const double T0 = std::clamp(params_.duration_nominal_factor * dist / speed,
                               params_.duration_min, params_.duration_max);
  const Eigen::Vector3d j0 = params_.plan_from_jerk ? state.j_W : Eigen::Vector3d::Zero();
  auto make = [&](double T) {
    StopTrajectory traj;
    traj.t0 = t0;
    traj.duration = T;
    traj.yaw_duration = T;
    for (int a = 0; a < 3; ++a) {
      traj.axis[a] = Polynomial::Stop(state.p_W[a], state.v_W[a], state.a_W[a], j0[a], e_W[a], T);
    }
    traj.yaw = Polynomial::Stop(state.yaw, state.yaw_rate, 0.0, 0.0,
                                Polynomial::FreeStopEnd(state.yaw, state.yaw_rate, 0, 0, T),
                                T);
    return traj;
  };
  double last_T = -1.0;
  double below = params_.duration_min;  // the largest duration known infeasible (or the floor)
  bool below_known = false;
  for (int i = 0; i < params_.duration_steps; ++i) {
    const double T = std::clamp(T0 * std::pow(params_.duration_ratio, i - 2),
                                params_.duration_min, params_.duration_max);
    if (T <= last_T) continue;  // clamping made duplicates
    last_T = T;
    StopTrajectory traj = make(T);
    // peak_speed is written only by a call that finds its trajectory feasible: the last such
    // call below is the one returned.
    if (!Feasible(params_, traj, peak_speed)) {
      below = T;
      below_known = true;
      continue;
    }
    // The shortest feasible T lies in (below, T]: bisect. The floor itself may be feasible.
    double lo = below, hi = T;
    if (params_.duration_refine > 0 && !below_known && lo < hi) {
      StopTrajectory floor = make(lo);
      if (Feasible(params_, floor, peak_speed)) hi = lo, traj = floor;
    }
    for (int k = 0; k < params_.duration_refine && hi > lo; ++k) {
      const double mid = 0.5 * (lo + hi);
      StopTrajectory m = make(mid);
      if (Feasible(params_, m, peak_speed)) {
        hi = mid;
        traj = m;
      } else {
        lo = mid;
      }
    }
    *out = traj;
    return true;
  }
  return false;
}

bool StopPlanner::CollisionFree(const StopTrajectory& traj, const MapQuery& map,
                                double peak_speed) const {
  const double inset = Inset(params_);
  const double T = traj.duration;
  // Time step so that consecutive samples are at most check_spacing apart in arc length
  // (5 % headroom over the sampled peak speed).
  const double speed = std::max(peak_speed * 1.05, 1e-6);
  const int n = std::clamp(static_cast<int>(std::ceil(speed * T / params_.check_spacing)) + 1,
                           2, 20000);
  const Eigen::Vector3d start = traj.Position(0.0);
  const double res = map.Resolution();
  const double exempt2 = params_.vehicle_radius * params_.vehicle_radius;
  Eigen::Vector3d last_cell = Eigen::Vector3d::Constant(kNaN);
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector3d p = traj.Position(T * s / (n - 1));
    if (!bounds_.Contains(p, inset)) return false;
    if (obstacles_.AnyWithin(p, required_clearance_)) return false;
    if ((p - start).squaredNorm() <= exempt2) continue;
    // One free-space query per map cell visited (cells are aligned to multiples of res).
    const Eigen::Vector3d cell = (p / res).array().floor().matrix();
    if (cell == last_cell) continue;
    if (map.OccupancyAt(p) != Occupancy::kFree) return false;
    last_cell = cell;
  }
  return true;
}

bool StopPlanner::Plan(double t0, const VehicleState& state, const MapQuery& map,
                       uint64_t seed, StopTrajectory* out) {
  // With a profile attached, each phase's wall time is added to its field (lap() reads the
  // clock once per phase boundary; without one it reads nothing).
  using Clock = std::chrono::steady_clock;
  Clock::time_point mark = profile_ ? Clock::now() : Clock::time_point{};
  auto lap = [&](double PlanProfile::*phase) {
    if (!profile_) return;
    const Clock::time_point now = Clock::now();
    profile_->*phase += std::chrono::duration<double>(now - mark).count();
    mark = now;
  };
  if (profile_) ++profile_->plans;
  grid_.clear();
  cost_.clear();
  samples_.clear();
  verdicts_.clear();
  tried_ = 0;
  Gather(state, map);
  lap(&PlanProfile::gather);
  if (profile_) profile_->points += static_cast<long>(obstacles_.points().size());
  if (state.v_W.norm() > 0.0) {
    BuildEscapeGrid(params_, state.p_W, state.v_W, map, obstacles_, bounds_, &grid_, &cost_);
    lap(&PlanProfile::grid);
    StratifiedSample(params_, cost_, seed, &samples_);
    lap(&PlanProfile::sampling);
  }
  verdicts_.assign(samples_.size(), kUntried);
  for (size_t c = 0; c < samples_.size(); ++c) {
    ++tried_;
    if (profile_) ++profile_->candidates;
    StopTrajectory traj;
    double peak = 0.0;
    const bool feasible = Solve(t0, state, grid_[samples_[c]], &traj, &peak);
    lap(&PlanProfile::solve);
    if (!feasible) {
      verdicts_[c] = kInfeasible;
      continue;
    }
    const bool free = CollisionFree(traj, map, peak);
    lap(&PlanProfile::collision);
    if (!free) {
      verdicts_[c] = kCollides;
      continue;
    }
    verdicts_[c] = kAccepted;
    *out = traj;
    return true;
  }
  *out = Fallback(t0, state, map, /*gather=*/false);
  if (profile_) ++profile_->fallbacks;
  lap(&PlanProfile::fallback);
  return false;
}

StopTrajectory StopPlanner::Fallback(double t0, const VehicleState& state,
                                     const MapQuery& map, bool gather) {
  if (gather) Gather(state, map);
  // Candidates: the free-end ladder (shortest first), then the straight brake. The first
  // feasible and collision-free one wins; when none is, the feasible one whose path keeps
  // the largest clearance from the observed points (the least bad), else the brake.
  const Eigen::Vector3d j0 = params_.plan_from_jerk ? state.j_W : Eigen::Vector3d::Zero();
  std::vector<StopTrajectory> feasible;
  std::vector<double> peaks;
  const int n = params_.fallback_steps;
  const double lo = params_.fallback_duration_min, hi = params_.fallback_duration_max;
  for (int i = 0; i <= n; ++i) {
    StopTrajectory traj;
    if (i == n) {
      traj = Brake(t0, state);
    } else {
      const double T =
          (n == 1) ? lo : lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
      traj.t0 = t0;
      traj.duration = T;
      traj.yaw_duration = T;
      for (int a = 0; a < 3; ++a) {
        const double xf =
            Polynomial::FreeStopEnd(state.p_W[a], state.v_W[a], state.a_W[a], j0[a], T);
        traj.axis[a] = Polynomial::Stop(state.p_W[a], state.v_W[a], state.a_W[a], j0[a], xf, T);
      }
      traj.yaw = Polynomial::Stop(
          state.yaw, state.yaw_rate, 0.0, 0.0,
          Polynomial::FreeStopEnd(state.yaw, state.yaw_rate, 0, 0, T), T);
    }
    double peak = 0.0;
    // The brake's acceleration steps at its start: checked on its own terms (Brake()
    // already respects the limits), the ladder by Feasible().
    if (i < n && !Feasible(params_, traj, &peak)) continue;
    if (i == n) peak = state.v_W.norm();
    if (CollisionFree(traj, map, peak)) return traj;
    feasible.push_back(traj);
    peaks.push_back(peak);
  }
  int best = static_cast<int>(feasible.size()) - 1;  // the brake
  double best_clear = -1.0;
  for (int i = 0; i < static_cast<int>(feasible.size()); ++i) {
    const double c = PathClearance(feasible[i], peaks[i]);
    if (c > best_clear) {
      best_clear = c;
      best = i;
    }
  }
  return feasible[best];
}

double StopPlanner::PathClearance(const StopTrajectory& traj, double peak_speed) const {
  const double cap = Inset(params_);
  const double T = traj.duration;
  const double speed = std::max(peak_speed * 1.05, 1e-6);
  const int n = std::clamp(static_cast<int>(std::ceil(speed * T / params_.check_spacing)) + 1,
                           2, 20000);
  double worst = cap;
  for (int s = 0; s < n; ++s) {
    const Eigen::Vector3d p = traj.Position(T * s / (n - 1));
    worst = std::min(worst, obstacles_.Clearance(p, cap));
  }
  return worst;
}

StopTrajectory StopPlanner::Brake(double t0, const VehicleState& state) const {
  StopTrajectory traj;
  traj.t0 = t0;
  const double speed = state.v_W.norm();
  const Eigen::Vector3d u = speed > 0.0 ? Eigen::Vector3d(state.v_W / speed)
                                        : Eigen::Vector3d::Zero();
  // Largest deceleration a <= a_max along -u that the vehicle can fly (ThrustFeasible: thrust
  // range and tilt), by bisection (the feasible set of a is an interval from 0).
  double a = params_.a_max;
  if (!ThrustFeasible(params_, -a * u)) {
    double lo = 0.0, hi = params_.a_max;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (ThrustFeasible(params_, -mid * u) ? lo : hi) = mid;
    }
    a = lo;
  }
  a = std::max(1e-3, a);
  const double T = speed / a;
  for (int i = 0; i < 3; ++i) {
    Polynomial::Coefficients c{};
    c[0] = state.p_W[i];
    c[1] = state.v_W[i];
    c[2] = -0.5 * a * u[i];
    traj.axis[i] = Polynomial(c);
  }
  traj.duration = T;
  traj.yaw_duration = std::max(T, params_.duration_min);
  traj.yaw = Polynomial::Stop(
      state.yaw, state.yaw_rate, 0.0, 0.0,
      Polynomial::FreeStopEnd(state.yaw, state.yaw_rate, 0, 0, traj.yaw_duration),
      traj.yaw_duration);
  return traj;
}

}  // namespace skystop::safety
