#pragma once
// A simulated range sensor driven by the true world: exact ray-shape intersection against
// the arena's primitives and the ground, with range noise and dropouts. The default is an
// omnidirectional scanner (rays spread evenly over the whole sphere, so every direction the
// operator can command is covered), re-oriented randomly about z each scan so that coverage
// fills in over time.

#include "safety/random.h"
#include "engine/world.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace skystop {

/// Sensor parameters (assets/sensor.yaml).
struct SensorParams {
  int rays = 2000;             ///< rays per scan, on a Fibonacci sphere
  double elevation_min_deg = -90.0;  ///< rays below this elevation are dropped
  double elevation_max_deg = 90.0;   ///< and above this
  double range = 10.0;         ///< maximum range (m)
  double min_range = 0.05;     ///< returns closer than this are discarded (m)
  double rate_hz = 10.0;       ///< scans per second
  double range_noise = 0.01;   ///< standard deviation of the range error (m)
  double dropout = 0.01;       ///< probability a ray returns nothing
  double map_resolution = 0.1; ///< observed-map cell edge (m)
  double carve_range = 5.0;    ///< free space is carved along rays up to this distance (m)
  bool eager_octree = false;   ///< update the OcTree at every scan instead of on demand
};

/// One ray's result: where it ended, and whether it hit a surface (false: max range).
struct Return {
  Eigen::Vector3f end_W;
  bool hit;
};

/// One scan taken from an origin.
struct Scan {
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  std::vector<Return> returns;
};

/// The sensor: a fixed ray pattern, a seeded noise stream.
class RangeSensor {
 public:
  RangeSensor(const SensorParams& params, uint64_t seed);
  /// Casts every ray from origin against the true world; fills *scan.
  void Take(const WorldIndex& world, const Eigen::Vector3d& origin_W, Scan* scan);
  /// The same, drawing the scan's rotation, dropouts and noise from `noise` instead of the
  /// sensor's own stream (a trial keeps that stream in its saved state).
  void Take(const WorldIndex& world, const Eigen::Vector3d& origin_W, Rng* noise, Scan* scan);
  /// The stream a sensor built with `seed` starts with.
  static Rng NoiseStream(uint64_t seed);
  const SensorParams& params() const { return params_; }

 private:
  SensorParams params_;
  std::vector<Eigen::Vector3d> dirs_;  ///< unit directions in the sensor frame
  Rng rng_;
};

}  // namespace skystop
