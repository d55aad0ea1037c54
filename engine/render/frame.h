#pragma once
// What the renderer is told about one instant of a trial: the world, the vehicle pose, and
// optionally the safety module's diagnostics. Plain data, no GL; pointers are borrowed
// (the caller keeps them alive until the scene has been built).

#include "engine/world.h"
#include "safety/supervisor.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace skystop::render {

/// What the safety net is doing and what the pilot can do about it: the HUD's guidance (in
/// words and a stick picture) and the scene's accepted-direction arrows.
struct Guidance {
  safety::Phase phase = safety::Phase::kFree;  ///< the supervisor's, of the latest step
  double held_s = std::numeric_limits<double>::quiet_NaN();  ///< time held so far (s)
  /// Since the last hand-back (s; NaN: none yet).
  double since_handback_s = std::numeric_limits<double>::quiet_NaN();
  safety::HandBackVerdict last;  ///< the verdict on the pilot's command of the latest step
  /// While held: the hand-back rule's verdict on a full-stick push in each of `accepted`'s
  /// directions (sector k: world yaw 2 pi k / n), 1 accepted, 0 refused. Empty otherwise.
  std::vector<int8_t> accepted;
  double yaw = 0.0;  ///< the vehicle's heading (rad), for the stick picture (forward is up)
  double beta = 0.3;
};

/// A screen drawn centred over the view (start, countdown, result): a title and lines.
struct ScreenPanel {
  std::string title;               ///< "" : no panel
  float title_scale = 2.0f;        ///< the title's size over the HUD text's
  Eigen::Vector4f title_rgba = Eigen::Vector4f(0.96f, 0.97f, 0.98f, 1.0f);
  std::vector<std::string> lines;  ///< below the title; a line starting "> " is highlighted
  float anchor_x = 0.5f;           ///< 0.5: centred; 1: against the right edge
};

/// One frame's input to the scene builder.
struct FrameInput {
  const World* world = nullptr;  ///< required

  // Vehicle.
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();                  ///< position (m)
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();       ///< attitude, body -> world
  std::array<double, 4> rotor_angle = {0.0, 0.0, 0.0, 0.0};       ///< rotor spin angles (rad)
  double arm_length = 0.09;    ///< motor distance from the centre (m)
  double rotor_radius = 0.0635;  ///< (m)
  double speed = 0.0;          ///< |v| (m/s), for the HUD
  double t = 0.0;              ///< sim time (s); drives camera smoothing

  // Safety (all optional).
  const safety::Diagnostics* diag = nullptr;  ///< null: nothing drawn
  bool has_safety = false;                    ///< false: no gauge / state on the HUD
  safety::SupervisorState state = safety::SupervisorState::kMonitoring;
  double c_stop_min = std::numeric_limits<double>::quiet_NaN();  ///< NaN: nothing ahead
  /// During a stop and the hold after it (the monitor is not judging then): the C_stop that
  /// triggered the stop, which the gauge shows instead (NaN: none).
  double c_stop_at_stop = std::numeric_limits<double>::quiet_NaN();
  double beta = 0.3;
  int stops_issued = 0;
  std::string safety_mode;  ///< "off" | "on" | "brake" | "limiter" (shown as given)
  Guidance guidance;
  /// Seconds since the last stop was planned (NaN: none): candidates fade over a second.
  double plan_age_s = std::numeric_limits<double>::quiet_NaN();
  bool legend = false;  ///< draw the legend of the safety overlay's symbols
  // The collision, when the trial has one: marked in the scene and named on screen.
  bool collided = false;
  Eigen::Vector3d collision_W = Eigen::Vector3d::Zero();
  std::string collision_object;  ///< the world's name for what was hit ("forest#17", ...)

  // Extras.
  std::vector<std::string> hud_lines;                      ///< extra HUD text, top-left
  /// false: a screen replaces the flight HUD (no speed or safety lines, gauge or guidance).
  bool flight_hud = true;
  ScreenPanel panel;
  const std::vector<Eigen::Vector3f>* voxels_W = nullptr;  ///< observed occupied voxel centres
  double voxel_size = 0.1;                                 ///< edge of a drawn voxel (m)
  const std::vector<Eigen::Vector3d>* track_W = nullptr;   ///< past positions, oldest first
};

/// Builds a FrameInput with the vehicle hovering at the world's start pose.
FrameInput StartPose(const World& world);

}  // namespace skystop::render
