#include "tests/render/test_worlds.h"

#include <cmath>

namespace skystop::render::test {

World SmallWorld() {
  World w;
  w.name = "small";
  w.bounds_min = Eigen::Vector3d(-5, -5, 0);
  w.bounds_max = Eigen::Vector3d(10, 5, 4);
  w.start_W = Eigen::Vector3d(0, 0, 1.5);
  w.start_yaw = 0.0;
  w.goal_W = Eigen::Vector3d(9, 0, 1.5);
  w.goal_radius = 0.8;
  Obstacle box;
  box.type = Obstacle::Type::kBox;
  box.origin_W = Eigen::Vector3d(4, 0, 1.0);
  box.size = Eigen::Vector3d(0.8, 0.8, 2.0);
  box.tag = "box";
  box.name = "box#0";
  w.obstacles.push_back(box);
  for (int i = 0; i < 3; ++i) {
    Obstacle t;
    t.type = Obstacle::Type::kCylinder;
    t.origin_W = Eigen::Vector3d(2.0 + 2.5 * i, 3.0 - 6.0 * (i % 2), 0.0);
    t.radius = 0.25;
    t.height = 4.0;
    t.tag = "trunk";
    t.name = "trunk#" + std::to_string(i);
    w.obstacles.push_back(t);
  }
  return w;
}

World ForestWorld(int trunks) {
  World w;
  w.name = "forest-bench";
  w.bounds_min = Eigen::Vector3d(-5, -10, 0);
  w.bounds_max = Eigen::Vector3d(45, 10, 6);
  w.start_W = Eigen::Vector3d(-3, 0, 1.5);
  w.goal_W = Eigen::Vector3d(44, 0, 1.5);
  const int cols = 20, rows = (trunks + cols - 1) / cols;
  for (int i = 0; i < trunks; ++i) {
    const int c = i % cols, r = i / cols;
    Obstacle t;
    t.type = Obstacle::Type::kCylinder;
    // Deterministic jitter (no RNG needed).
    const double jx = 0.6 * std::sin(12.9898 * i), jy = 0.6 * std::cos(78.233 * i);
    t.origin_W = Eigen::Vector3d(2.0 + 2.0 * c + jx, -10.0 + 20.0 * (r + 0.5) / rows + jy, 0.0);
    t.radius = 0.15 + 0.2 * (0.5 + 0.5 * std::sin(3.7 * i));
    t.height = 8.0;
    t.tag = "trunk";
    w.obstacles.push_back(t);
  }
  return w;
}

}  // namespace skystop::render::test
