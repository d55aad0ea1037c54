#include "safety/monitor.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skystop::safety {

double CStop(const SafetyParams& params, const Eigen::Vector3d& r_W,
             const Eigen::Vector3d& v_W) {
  const double speed = v_W.norm();
  const double dist = r_W.norm();
  if (!(speed > 0.0) || !(dist > 0.0)) return kNaN;
  const double proj = v_W.dot(r_W) / (speed * dist);
  if (proj < 0.0) return kNaN;
  return params.w1 * dist - params.w2 * speed +
         params.w3 * std::acos(std::min(1.0, proj));
}

double StoppingDistance(const SafetyParams& params, double speed) {
  return params.path_reaction * speed + speed * speed / (2.0 * params.path_decel) +
         std::min(params.path_buffer, params.path_buffer_time * speed);
}

double MonitorRadius(const SafetyParams& params, double speed, double extra_horizon) {
  const double bound = (params.beta + params.w2 * speed) / params.w1;
  double r = std::min(params.search_radius, std::max(bound, params.always_stop_distance));
  if (params.path_trigger) {
    r = std::max(r, StoppingDistance(params, speed) + extra_horizon + params.vehicle_radius +
                        params.collision_margin);
  }
  return r + 1e-3;
}

double EnvelopeSpeed(const SafetyParams& params) {
  if (!(params.envelope_range > 0.0)) return std::numeric_limits<double>::infinity();
  // Solve reaction v + v^2 / (2 decel) + buffer + R = range for v >= 0.
  const double c = params.envelope_range - params.path_buffer - params.vehicle_radius -
                   params.collision_margin;
  if (c <= 0.0) return 0.0;
  const double a = 1.0 / (2.0 * params.path_decel), b = params.path_reaction;
  return (-b + std::sqrt(b * b + 4.0 * a * c)) / (2.0 * a);
}

MonitorResult Monitor::Evaluate(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                                const MapQuery& map,
                                std::vector<Eigen::Vector3d>* evaluated_W,
                                double extra_horizon) {
  // Long (130 lines) because: the per-step hot path: one pass over the points applying the three
  // rules (C_stop, always-stop, swept path), which share each point's terms.
  MonitorResult out;
  if (evaluated_W) evaluated_W->clear();
  const double speed = v_W.norm();
  if (!std::isfinite(speed) || speed <= 0.0) return out;
  // Below speed_floor C_stop and the always-stop rule say nothing (the paper's floor); the
  // hull sweep still runs: a creep of millimetres a second still meets what it creeps into.
  const bool rated = speed >= params_.speed_floor;
  if (!rated && !params_.path_trigger) return out;
  const Eigen::Vector3d u = v_W / speed;

  points_.clear();
  map.OccupiedWithin(p_W, MonitorRadius(params_, speed, extra_horizon), &points_);

  // Keep the points ahead (proj >= 0 <=> u.r >= 0, no square root needed).
  ahead_.clear();
  for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
    const Eigen::Vector3d r = points_[i] - p_W;
    const double d2 = r.squaredNorm();
    if (d2 <= 0.0) continue;  // a point at the vehicle's centre has no direction
    if (u.dot(r) < 0.0) continue;
    ahead_.emplace_back(d2, i);
  }
  if (params_.k > 0 && static_cast<int>(ahead_.size()) > params_.k) {
    std::nth_element(ahead_.begin(), ahead_.begin() + params_.k, ahead_.end());
    ahead_.resize(params_.k);
  }
  out.evaluated = static_cast<int>(ahead_.size());

  double best = std::numeric_limits<double>::infinity();
  int best_i = -1;
  double best_dist = kNaN, best_angle = kNaN;
  double always_d2 = speed >= params_.always_stop_min_speed
                         ? params_.always_stop_distance * params_.always_stop_distance
                         : 0.0;
  int always_i = -1;
  const double speed_term = params_.w2 * speed;
  // Swept-path trigger (header comment): the point whose tube entry comes first along u.
  const double tube = params_.vehicle_radius + params_.collision_margin;
  const double tube2 = tube * tube;
  const double horizon = StoppingDistance(params_, speed) + extra_horizon;
  double path_entry = std::numeric_limits<double>::infinity();
  int path_i = -1;
  for (const auto& [d2, i] : ahead_) {
    const Eigen::Vector3d r = points_[i] - p_W;
    const double dist = std::sqrt(d2);
    const double along = u.dot(r);
    const double proj = std::min(1.0, along / dist);
    if (evaluated_W) evaluated_W->push_back(points_[i]);
    if (params_.path_trigger && along > 0.0) {
      const double s = std::min(along, horizon);
      const double dc2 = std::max(0.0, d2 - 2.0 * s * along + s * s);  // |r - s u|^2
      if (dc2 < tube2) {
        const double dc = std::sqrt(dc2);
        // Approaching: the sweep closes on the point by path_approach, or by
        // path_approach_ratio of its own length when it is shorter than that allows.
        if (dist - dc > std::min(params_.path_approach, params_.path_approach_ratio * s)) {
          const double off2 = std::max(0.0, d2 - along * along);
          const double entry = along - std::sqrt(std::max(0.0, tube2 - off2));
          if (entry < path_entry) {
            path_entry = entry;
            path_i = i;
          }
        }
      }
    }
    if (!rated) continue;
    if (d2 < always_d2 && proj >= params_.always_stop_min_proj) {
      const double along = u.dot(r);
      const double off2 = std::max(0.0, d2 - along * along);  // squared distance to the line
      const double path = params_.vehicle_radius + params_.collision_margin;
      if (!params_.always_stop_on_path_only || off2 < path * path) {
        always_d2 = d2;
        always_i = i;
      }
    }
    // acos is concave on [0, 1], so acos(proj) >= (pi/2)(1 - proj): a cheap exact bound
    // that skips the acos for points that cannot beat the running minimum.
    const double lower = params_.w1 * dist - speed_term +
                         params_.w3 * 1.5707963267948966 * (1.0 - proj);
    if (lower >= best) continue;
    const double angle = std::acos(proj);
    const double c = params_.w1 * dist - speed_term + params_.w3 * angle;
    if (c < best) {
      best = c;
      best_i = i;
      best_dist = dist;
      best_angle = angle;
    }
  }
  // Points behind are outside the half-space the always-stop rule may also cover
  // (always_stop_min_proj < 0): scan them too in that case.
  if (rated && params_.always_stop_min_proj < 0.0 && always_d2 > 0.0) {
    for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
      const Eigen::Vector3d r = points_[i] - p_W;
      const double d2 = r.squaredNorm();
      if (d2 <= 0.0 || d2 >= always_d2 || u.dot(r) >= 0.0) continue;
      if (u.dot(r) / std::sqrt(d2) >= params_.always_stop_min_proj) {
        always_d2 = d2;
        always_i = i;
      }
    }
  }

  if (best_i >= 0) {
    out.c_stop_min = best;
    out.min_distance = best_dist;
    out.min_angle = best_angle;
    out.min_point_W = points_[best_i];
  }
  if (best_i >= 0 && best < params_.beta) {
    out.stop = true;
    out.trigger_W = points_[best_i];
    out.trigger_distance = best_dist;
    out.trigger_angle = best_angle;
    out.trigger_c_stop = best;
  }
  if (always_i < 0 && path_i >= 0) {
    out.path_stop = true;
    always_i = path_i;  // reported like the always-stop rule's point
  } else if (always_i >= 0) {
    out.always_stop = true;
    out.path_stop = path_i >= 0;
  }
  if (always_i >= 0) {
    if (!out.stop) {
      out.stop = true;
      const Eigen::Vector3d r = points_[always_i] - p_W;
      out.trigger_W = points_[always_i];
      out.trigger_distance = r.norm();
      out.trigger_angle = std::acos(std::clamp(u.dot(r) / r.norm(), -1.0, 1.0));
      out.trigger_c_stop = params_.w1 * out.trigger_distance - speed_term +
                           params_.w3 * out.trigger_angle;
    }
  }
  return out;
}

}  // namespace skystop::safety
