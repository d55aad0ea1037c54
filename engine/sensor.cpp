#include "engine/sensor.h"

#include <cmath>

namespace skystop {

Rng RangeSensor::NoiseStream(uint64_t seed) { return Rng(MixSeed(seed, 0x5E4503ull)); }

RangeSensor::RangeSensor(const SensorParams& p, uint64_t seed)
    : params_(p), rng_(NoiseStream(seed)) {
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double emin = std::sin(p.elevation_min_deg * M_PI / 180.0);
  const double emax = std::sin(p.elevation_max_deg * M_PI / 180.0);
  for (int i = 0; i < p.rays; ++i) {
    const double z = 1.0 - (i + 0.5) * 2.0 / p.rays;
    if (z < emin - 1e-12 || z > emax + 1e-12) continue;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double a = golden * i;
    dirs_.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
}

void RangeSensor::Take(const WorldIndex& world, const Eigen::Vector3d& o, Scan* scan) {
  Take(world, o, &rng_, scan);
}

void RangeSensor::Take(const WorldIndex& world, const Eigen::Vector3d& o, Rng* stream, Scan* scan) {
  Rng& rng = *stream;
  scan->origin_W = o;
  scan->returns.clear();
  scan->returns.reserve(dirs_.size());
  // A fresh random rotation about z for each scan.
  const double a = rng.Uniform(0, 2 * M_PI), ca = std::cos(a), sa = std::sin(a);
  for (const Eigen::Vector3d& d0 : dirs_) {
    const Eigen::Vector3d d(ca * d0.x() - sa * d0.y(), sa * d0.x() + ca * d0.y(), d0.z());
    const double drop = rng.Uniform();
    const double noise = rng.Normal() * params_.range_noise;
    if (drop < params_.dropout) continue;
    double t;
    if (world.Raycast(o, d, params_.range, &t)) {
      t = std::max(0.0, t + noise);
      if (t < params_.min_range) continue;
      scan->returns.push_back({(o + t * d).cast<float>(), true});
    } else {
      scan->returns.push_back({(o + params_.range * d).cast<float>(), false});
    }
  }
}

}  // namespace skystop
