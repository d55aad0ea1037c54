#pragma once
// Stage one of rendering: fills an abstract Scene from a FrameInput (no GL here). Cameras
// are chosen here too; the follow camera's smoothing runs on sim time (FrameInput::t), so
// the same inputs give the same pictures.

#include "engine/render/frame.h"
#include "engine/render/scene.h"

#include <string>

namespace skystop::render {

/// Which camera the main view uses.
enum class CameraMode {
  kFollow,    ///< third person, behind and above the vehicle, smoothed on sim time
  kFpv,       ///< first person, rigidly on the vehicle's nose (it rolls and pitches with it)
  kTop,       ///< top-down (orthographic), centred on the vehicle over a window (top_window)
  kClose,     ///< follow, close behind (a stop fills the picture)
  kFpvLevel,  ///< first person on the nose, horizon level: heading only, no roll or pitch
};
constexpr int kCameraModeCount = 5;

/// "follow" | "fpv" | "top" | "close" | "fpv-level".
const char* ToString(CameraMode mode);
/// Parses "follow" | "fpv" | "top" | "close" | "fpv-level"; throws InputError (naming
/// `field`) otherwise.
CameraMode ParseCameraMode(const std::string& s, const std::string& field = "--camera");

/// What to draw besides the world and the vehicle.
struct SceneOptions {
  int width = 640, height = 480;  ///< the output image, for the HUD layout
  bool hud = true;                ///< text, C_stop gauge
  bool minimap = true;            ///< top-down inset (not drawn in kTop mode)
  bool safety_overlay = true;     ///< diagnostics points, candidates, stop path
  bool vehicle = true;
};

/// What the HUD's guidance says: what the safety net is doing and what the pilot can do
/// about it (the banner in the lower third; "SAFETY OFF" at the top centre).
struct GuidanceText {
  enum Level { kNone, kGood, kHeld, kWarning };
  std::string headline;  ///< "" : nothing to say
  std::string detail;
  Level level = kNone;
};
/// The guidance for one frame: the stop ("release the sticks"), the hold (how long, the
/// accepted pushes in words, a refused command's reason), the hand-back ("control
/// returned", for 2 s), or "SAFETY OFF".
GuidanceText DescribeGuidance(const FrameInput& in);

/// The top camera's default window: the metres of arena it shows across its shorter side.
constexpr float kDefaultTopWindow = 20.0f;

/// The camera for `mode` with no smoothing (the follow camera snapped to its goal pose).
/// top_window: the top camera's window (m, centred on the vehicle); 0: the whole arena.
Camera MakeCamera(CameraMode mode, const FrameInput& in, float aspect, float top_window = kDefaultTopWindow);
/// A camera that sees a collision: about 3.5 m from the contact point, on the first side
/// (from behind the approach round to the front) with a clear line of sight to it, looking
/// at it so that it appears at `screen_x` of the width (0.5: the centre).
Camera CollisionCamera(const World& world, const Eigen::Vector3d& contact_W, const Eigen::Vector3d& from_W,
                       float aspect, float screen_x = 0.5f);

/// The minimap's camera: north-up orthographic, centred on the vehicle.
Camera MinimapCamera(const FrameInput& in, float half_height_m = 12.0f);

/// A camera whose follow mode lags behind the vehicle with first-order smoothing over sim
/// time (time constant tau). Deterministic: its state depends only on the inputs passed.
class CameraRig {
 public:
  explicit CameraRig(CameraMode mode = CameraMode::kFollow, double tau = 0.35);
  /// The top camera's window (m; 0: the whole arena).
  void set_top_window(float metres) { top_window_ = metres; }
  /// Advances the smoothing to in.t (a jump back in time, or the first call, snaps).
  Camera Update(const FrameInput& in, float aspect);
  CameraMode mode() const { return mode_; }
  void set_mode(CameraMode mode);
  /// Forget the smoothing state; the next Update snaps.
  void Reset();

 private:
  CameraMode mode_;
  double tau_;
  float top_window_ = kDefaultTopWindow;
  bool has_state_ = false;
  double t_ = 0.0;
  double yaw_ = 0.0;  ///< smoothed heading the follow camera looks along
  double arm_ = 0.0;  ///< m from the vehicle to the eye (the spring arm, see KeepInSight)
  /// Keeps the vehicle in sight of *cam: the look-at point and the eye pulled in front of
  /// whatever stands between them and the vehicle (dt < 0: snap).
  void KeepInSight(const World& w, const Eigen::Vector3d& vehicle_W, double dt, Camera* cam);
  Eigen::Vector3d focus_W_ = Eigen::Vector3d::Zero();  ///< smoothed vehicle position
};

/// Fills *scene (cleared first) with the world, the vehicle, the safety overlay and the HUD
/// as seen from `camera`.
void BuildScene(const FrameInput& in, const Camera& camera, const SceneOptions& opts,
                Scene* scene);

}  // namespace skystop::render
