#pragma once
// The arena: bounds, start, goal and the true obstacle geometry, loaded from a world file
// (interfaces.md section 2). This is ground truth: the physics, the sensor and the metrics
// use it; the safety module never does.

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace skystop {

/// One static obstacle of the true world.
struct Obstacle {
  enum class Type { kCylinder, kBox, kSphere };
  Type type = Type::kBox;
  /// Cylinder: centre of the base disc. Box and sphere: the centre.
  Eigen::Vector3d origin_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< box: full edge lengths
  double radius = 0.0;                             ///< cylinder, sphere
  double height = 0.0;                             ///< cylinder (vertical axis)
  double yaw = 0.0;                                ///< box: rotation about z (rad)
  std::string name;  ///< "box#3", "cylinder#0", "forest#17": names contacts in summaries
  std::string tag;   ///< free-form role for rendering: "trunk", "shelf", "wall", ...

  /// Distance from p_W to the surface (negative inside).
  double SignedDistance(const Eigen::Vector3d& p_W) const;
  /// Axis-aligned bounding box.
  void Aabb(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const;
  /// Smallest t in [0, t_max] where the ray o + t d (|d| = 1) enters the obstacle; false if none.
  bool Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double* t) const;
};

/// The longest flight a world or --max-time may ask for, in simulated seconds (an hour: a
/// minute of wall time at the simulator's speed). `--max-time 1e308` flew for ever.
constexpr double kMaxFlightTime = 3600.0;
/// The most obstacles a world may hold, explicit and generated together (a large warehouse
/// many times over; the generators' gap test is quadratic in it).
constexpr long long kMaxObstacles = 20000;
/// Observed points below this height (m) are the floor's: the ground is z = 0 and the map's
/// floor voxels lie within a cell of it. Plots and the queried-point tracks keep them apart.
constexpr double kFloorPointMaxZ = 0.25;

/// A loaded arena (constant during a trial).
struct World {
  std::string name;
  std::string source;  ///< the file it came from
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();
  double start_yaw = 0.0;  ///< rad
  Eigen::Vector3d goal_W = Eigen::Vector3d::Zero();
  double goal_radius = 1.0;
  double max_time = 60.0;  ///< s, at most kMaxFlightTime
  std::vector<Obstacle> obstacles;
  /// Optional hints for the operator model: points a person would fly through on the way to
  /// the goal (a warehouse's aisles). Extension of the contract's format (key `route`).
  std::vector<Eigen::Vector3d> route;
  int forest_generators = 0;  ///< forest generators the file has

  bool InBounds(const Eigen::Vector3d& p_W) const;
};

/// The built-in worlds (worlds/NAME.yaml), in the game's arena order.
std::vector<std::string> BuiltinWorlds();

/// Resolves a built-in world name ("forest", "warehouse", "thicket") or returns the path as given.
std::string ResolveWorldPath(const std::string& name_or_path);

/// Settings applied while a world is loaded (the game's start screen).
struct WorldOptions {
  /// Scales the number of trunks every forest generator places (1: as the file says).
  double forest_density = 1.0;
};

/// Loads and validates a world file; `seed` is mixed into generators that are not `fixed`.
/// Throws InputError naming file, line and field.
World LoadWorld(const std::string& name_or_path, uint64_t seed);
World LoadWorld(const std::string& name_or_path, uint64_t seed, const WorldOptions& options);

/// True if the world file has a forest generator (the density setting applies to it).
bool HasForestGenerator(const World& w);

/// Fast ground-truth queries over a world's obstacles (uniform x-y grid of buckets).
class WorldIndex {
 public:
  explicit WorldIndex(const World& world, double cell = 2.0);
  /// Distance from p_W to the nearest obstacle surface (ground excluded); +inf if none.
  /// *which receives the obstacle's index when non-null.
  double NearestDistance(const Eigen::Vector3d& p_W, int* which = nullptr) const;
  /// First hit of a ray (|d| = 1) against obstacles and the ground plane z = 0, within t_max.
  /// Returns false when nothing is hit.
  bool Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double* t) const;

 private:
  const World* world_;
  double cell_;
  Eigen::Vector2d lo_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> buckets_;
  mutable std::vector<uint32_t> stamp_;  ///< per-query visit marks (one index per thread)
  mutable uint32_t epoch_ = 0;
};

}  // namespace skystop
