#pragma once
// Helpers shared by the engine tests: a per-test temporary directory, small world and pilot
// files written into it, and a flight harness that drives Physics + controller directly.

#include "engine/controller.h"
#include "engine/physics.h"
#include "engine/param_table.h"
#include "engine/vehicle.h"
#include "engine/world.h"
#include "safety/types.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace skystop::testing {

/// A fresh directory under $TMPDIR (or /tmp), removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/skystop_test_XXXXXX";
    char* p = mkdtemp(tmpl.data());
    if (!p) ADD_FAILURE() << "mkdtemp failed for " << tmpl;
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  /// Writes `content` to path()/name and returns the full path.
  std::string Write(const std::string& name, const std::string& content) const {
    const std::string file = path_ + "/" + name;
    std::ofstream out(file, std::ios::binary);
    out << content;
    if (!out) ADD_FAILURE() << "cannot write " << file;
    return file;
  }

 private:
  std::string path_;
};

/// The shipped vehicle parameters (assets/vehicle.yaml).
inline VehicleParams ShippedVehicle() {
  return LoadVehicleParams(std::string(SKYSTOP_ASSETS_DIR) + "/vehicle.yaml");
}

/// A huge empty arena (ground plane only) for flight-dynamics tests.
inline World OpenWorld() {
  World w;
  w.name = "open";
  w.bounds_min = Eigen::Vector3d(-200, -200, 0);
  w.bounds_max = Eigen::Vector3d(200, 200, 100);
  w.start_W = Eigen::Vector3d(0, 0, 5);
  w.goal_W = Eigen::Vector3d(150, 150, 5);
  w.max_time = 1000;
  return w;
}

/// Physics + rotors + controller, stepped at the vehicle's fixed rate: the same loop a trial
/// runs, without sensing or safety.
class FlightSim {
 public:
  FlightSim(const VehicleParams& params, const World& world, const Eigen::Vector3d& p0_W,
            double yaw0)
      : params_(params), world_(world) {
    physics_ = std::make_unique<Physics>(world_, params_);
    physics_->Reset(p0_W, yaw0, &rotors_);
    body_ = physics_->Body();
    ResetController(body_, yaw0, &ctrl_);
  }
  FlightSim(const FlightSim&) = delete;  // Physics keeps a pointer to world_
  FlightSim& operator=(const FlightSim&) = delete;

  /// One velocity-mode control step.
  void Velocity(const safety::VelocityCommand& cmd) {
    Advance(VelocityStep(params_, cmd, body_, dt(), &ctrl_));
  }
  /// One tracking-mode control step.
  void Track(const safety::TrackingReference& ref) {
    Advance(TrackingStep(params_, ref, body_, &ctrl_));
  }
  /// Physics only, with the rotors as they are (for free flight).
  void Coast() {
    physics_->Step(rotors_, dt());
    body_ = physics_->Body();
    ++steps_;
  }

  double dt() const { return params_.Dt(); }
  double t() const { return steps_ * params_.Dt(); }
  long steps() const { return steps_; }
  const BodyState& body() const { return body_; }
  double yaw() const { return YawOf(body_.q_WB); }
  Physics& physics() { return *physics_; }
  const VehicleParams& params() const { return params_; }

 private:
  void Advance(const std::array<double, 4>& omega_cmd) {
    StepRotors(params_, omega_cmd, dt(), &rotors_);
    physics_->Step(rotors_, dt());
    body_ = physics_->Body();
    ++steps_;
  }

  VehicleParams params_;
  World world_;
  std::unique_ptr<Physics> physics_;
  RotorState rotors_;
  ControllerState ctrl_;
  BodyState body_;
  long steps_ = 0;
};

}  // namespace skystop::testing
