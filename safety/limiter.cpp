#include "safety/limiter.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skystop::safety {

double MaxSpeedFromDistance(double accel, double jerk, double distance) {
  if (!(distance > 0.0)) return 0.0;
  const double b = 4.0 * accel * accel / jerk;
  const double c = -2.0 * accel * distance;
  return 0.5 * (-b + std::sqrt(b * b - 4.0 * c));
}

VelocityLimiter::VelocityLimiter(const SafetyParams& params)
    : params_(params),
      bin_dist_(params.limiter_azimuth_bins + 2),
      bin_dir_(params.limiter_azimuth_bins + 2) {}

VelocityCommand VelocityLimiter::Limit(const Eigen::Vector3d& p_W, const Eigen::Vector3d& v_W,
                                       const VelocityCommand& pilot, const MapQuery& map) {
  const int nbins = params_.limiter_azimuth_bins;
  const int up = nbins, down = nbins + 1;
  const double safety = params_.vehicle_radius + params_.collision_margin +
                        params_.limiter_extra_distance;
  const double A = params_.limiter_max_accel, J = params_.limiter_max_jerk;
  // Obstacles farther than what the fastest of command and state could need are irrelevant.
  const double speed = std::max(pilot.v_W.norm(), v_W.allFinite() ? v_W.norm() : 0.0);
  const double need = safety + params_.limiter_delay * speed + speed * speed / (2.0 * A) +
                      speed * A / J + params_.grid_spacing;
  const double range = std::min(params_.limiter_range, need);

  std::fill(bin_dist_.begin(), bin_dist_.end(), std::numeric_limits<double>::infinity());
  points_.clear();
  map.OccupiedWithin(p_W, range, &points_);
  const double two_pi = 6.283185307179586476925;
  for (const Eigen::Vector3d& p : points_) {
    const Eigen::Vector3d r = p - p_W;
    const double rh = std::hypot(r.x(), r.y());
    if (rh <= params_.limiter_column_radius) {
      const int b = r.z() >= 0.0 ? up : down;
      const double d = std::abs(r.z());
      if (d < bin_dist_[b]) {
        bin_dist_[b] = d;
        bin_dir_[b] = Eigen::Vector3d(0, 0, r.z() >= 0.0 ? 1.0 : -1.0);
      }
    } else if (std::abs(r.z()) <= params_.limiter_slab_half_height) {
      double az = std::atan2(r.y(), r.x());
      if (az < 0.0) az += two_pi;
      const int b = std::min(nbins - 1, static_cast<int>(az / two_pi * nbins));
      if (rh < bin_dist_[b]) {
        bin_dist_[b] = rh;
        bin_dir_[b] = Eigen::Vector3d(r.x() / rh, r.y() / rh, 0.0);
      }
    }
  }

  VelocityCommand out = pilot;
  for (int pass = 0; pass < 3; ++pass) {
    for (int b = 0; b < nbins + 2; ++b) {
      if (!std::isfinite(bin_dist_[b])) continue;
      const Eigen::Vector3d& u = bin_dir_[b];
      const double approach = v_W.allFinite() ? std::max(0.0, v_W.dot(u)) : 0.0;
      const double d_eff = bin_dist_[b] - safety - params_.limiter_delay * approach;
      const double allow = MaxSpeedFromDistance(A, J, d_eff);
      const double along = out.v_W.dot(u);
      if (along > allow) out.v_W -= (along - allow) * u;
    }
  }
  return out;
}

}  // namespace skystop::safety
