// The follow and close cameras keep the vehicle in view through a hold: real trials held
// beside a trunk, a wall and in both arenas, every 1/30 s frame checked against the true
// geometry: the eye outside every obstacle, the line from the eye to the vehicle free, the
// vehicle inside the picture, and the eye never passing through an obstacle between frames.
#include "engine/render/scene.h"
#include "engine/render/scene_builder.h"
#include "engine/trial.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace skystop::render {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/camera-sight-" + name;
  std::ofstream(path) << text;
  return path;
}

double FirstHit(const World& w, const Eigen::Vector3d& o, const Eigen::Vector3d& to) {
  const double len = to.norm();
  double best = len;
  if (len < 1e-9) return best;
  for (const Obstacle& ob : w.obstacles) {
    double t;
    if (ob.Raycast(o, to / len, best, &t) && t < best) best = t;
  }
  return best;
}

struct Flight {
  std::string name, world, pilot;
};

class HoldInView : public ::testing::TestWithParam<Flight> {};

TEST_P(HoldInView, EveryFrameSeesTheVehicle) {
  const Flight& f = GetParam();
  const std::string pilot = Write(f.name + "-pilot.yaml", f.pilot);
  const std::string world = f.world.find('\n') == std::string::npos ? f.world : Write(f.name + "-world.yaml", f.world);
  Trial trial(MakeTrialConfig(world, pilot, safety::Method::kOn, 1, 14.0));
  const World& w = trial.world();
  for (CameraMode mode : {CameraMode::kFollow, CameraMode::kClose}) {
    Trial t(trial.config());
    CameraRig rig(mode);
    Eigen::Vector3d prev_eye = Eigen::Vector3d::Constant(std::nan(""));
    int held_frames = 0, frames = 0;
    double next_frame = 0;
    while (!t.Done()) {
      t.Step();
      if (t.t() + 1e-9 < next_frame) continue;
      next_frame += 1.0 / 30.0;
      FrameInput in;
      in.world = &w;
      in.p_W = t.body().p_W;
      in.q_WB = t.body().q_WB;
      in.t = t.t();
      const Camera cam = rig.Update(in, 16.0f / 9.0f);
      const Eigen::Vector3d eye = cam.eye.cast<double>(), v = t.body().p_W;
      ++frames;
      held_frames += t.supervisor().state() != safety::SupervisorState::kMonitoring;
      const std::string at = ToString(mode) + std::string(" at t = ") + std::to_string(t.t());
      for (const Obstacle& o : w.obstacles) ASSERT_GT(o.SignedDistance(eye), 0.0) << at << ": the eye is inside " << o.name;
      const Eigen::Vector3d to_vehicle = v - eye;
      const double clear_to = to_vehicle.norm() - 0.16;  // up to the hull
      ASSERT_GE(FirstHit(w, eye, to_vehicle.normalized() * std::max(clear_to, 0.0)), std::max(clear_to, 0.0) - 1e-9)
          << at << ": an obstacle hides the vehicle";
      Eigen::Vector2f px;
      ASSERT_TRUE(ProjectToPixel(cam, 1280, 720, v.cast<float>(), &px)) << at << ": the vehicle is behind the camera";
      ASSERT_TRUE(px.x() >= 0 && px.x() <= 1280 && px.y() >= 0 && px.y() <= 720)
          << at << ": the vehicle is out of the picture at " << px.transpose();
      if (prev_eye.allFinite()) {
        const Eigen::Vector3d step = eye - prev_eye;
        ASSERT_GE(FirstHit(w, prev_eye, step), step.norm() - 1e-9) << at << ": the eye passed through an obstacle";
      }
      prev_eye = eye;
    }
    EXPECT_GT(held_frames, 60) << "the flight should hold for more than two seconds";
    EXPECT_GT(frames, held_frames);
  }
}

const char* kTrunk =
    "name: trunk\n"
    "bounds: {min: [-4, -6, 0], max: [12, 6, 6]}\n"
    "start: {position: [0, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [10, 4, 1.5], radius: 0.5}\n"
    "obstacles:\n"
    "  - {type: cylinder, base: [3.2, 0, 0], radius: 0.3, height: 6, name: trunk}\n";
const char* kWall =
    "name: wall\n"
    "bounds: {min: [-4, -6, 0], max: [12, 6, 6]}\n"
    "start: {position: [0, 0, 1.5], yaw_deg: 20}\n"
    "goal: {position: [10, 4, 1.5], radius: 0.5}\n"
    "obstacles:\n"
    "  - {type: box, center: [3.5, 0, 2.5], size: [0.3, 10, 5], name: wall}\n";
const char* kPush = "type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 0.5, forward: 1.5}\n";
const char* kPushLeft = "type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 0.5, forward: 1.5, left: 0.6}\n";
const char* kPushLeftYaw =
    "type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 0.5, forward: 1.5, left: 0.6}\n"
    "  - {t: 6.0, forward: 1.5, left: 0.6, yaw_rate_deg: 25}\n";
const char* kPushYaw =
    "type: timeline\ncommands:\n  - {t: 0.0}\n  - {t: 0.5, forward: 1.5}\n  - {t: 6.0, forward: 1.5, yaw_rate_deg: 25}\n";

INSTANTIATE_TEST_SUITE_P(
    Holds, HoldInView,
    ::testing::Values(Flight{"trunk", kTrunk, kPush}, Flight{"trunk_yawing", kTrunk, kPushYaw},
                      Flight{"wall", kWall, kPush}, Flight{"forest", "forest", kPushLeftYaw},
                      Flight{"warehouse", "warehouse", kPushLeft}),
    [](const ::testing::TestParamInfo<Flight>& i) { return i.param.name; });

}  // namespace
}  // namespace skystop::render
