#pragma once
// Input for `skystop play`: a gamepad through SDL's GameController API (Mode 2, dead zone and
// expo from assets/gamepad.yaml, hot-plug), the keyboard when no gamepad is in use, or a
// script of timed synthetic events (tests, demos). Every source yields one InputFrame per
// rendered frame: the shaped sticks in [-1, 1] and the actions pressed since the last frame.
// Real devices are read only here (app/ layer).

#include <SDL.h>

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace skystop::game {

/// Logical stick axes (Mode 2): forward and left (right stick), up and yaw (left stick).
enum class Axis { kForward, kLeft, kUp, kYaw };
constexpr int kAxisCount = 4;

/// One-shot actions, from buttons or keys.
enum class Action {
  kCamera, kPause, kRestart, kSafety, kConfirm, kCancel, kNext,
  kMenuUp, kMenuDown, kMenuLeft, kMenuRight, kQuit, kRewind, kLegend, kSaveVideo, kMute,
  kSkipTutorial  ///< key K (and Esc / B in the tutorial); no pad button by default
};
constexpr int kActionCount = 17;
/// "camera", "pause", ... (the gamepad.yaml / script names).
const char* ActionName(Action a);
/// Parses an action name; false when unknown.
bool ParseAction(const std::string& s, Action* a);
/// "forward" | "left" | "up" | "yaw".
const char* AxisName(Axis a);
/// Parses "forward" | "left" | "up" | "yaw"; false when unknown.
bool ParseAxis(const std::string& s, Axis* a);

/// Shaped stick deflections in [-1, 1]: +forward, +left, +up, +yaw (counter-clockwise).
struct Sticks {
  std::array<double, kAxisCount> v = {0, 0, 0, 0};
  double operator[](Axis a) const { return v[static_cast<int>(a)]; }
  double& operator[](Axis a) { return v[static_cast<int>(a)]; }
  bool Neutral(double eps = 1e-9) const;
};

/// What the game sees of the input in one frame.
struct InputFrame {
  Sticks sticks;
  /// false: the controller in use was lost (or has not come back to centre); fly a hover.
  bool sticks_valid = true;
  std::vector<Action> actions;  ///< pressed since the previous frame, in order
  std::string source;           ///< "keyboard", "gamepad (NAME)", "script"
  std::string message;          ///< an on-screen notice about the input ("" when none)
  bool Has(Action a) const;
};

/// Stick layouts: Mode 2 (left stick climbs and yaws, right stick flies forward and
/// sideways) and Mode 1 (left stick forward and yaw, right stick climb and sideways).
enum class GamepadPreset { kMode2, kMode1 };

/// assets/gamepad.yaml.
struct GamepadConfig {
  GamepadPreset preset = GamepadPreset::kMode2;
  double deadzone = 0.08;  ///< fraction of travel ignored around the centre (every axis's default)
  double expo = 0.35;      ///< 0 linear .. 1 cubic (every axis's default)
  /// One command axis: which stick axis, and its own calibration.
  struct AxisBinding {
    SDL_GameControllerAxis axis = SDL_CONTROLLER_AXIS_INVALID;
    bool invert = false;
    double deadzone = -1, expo = -1;  ///< < 0: the config's deadzone and expo
    double centre = 0;  ///< the raw reading at rest (a pad that does not centre at 0)
    double travel = 1;  ///< the raw reading at full deflection, past the centre (|raw| reach)
  };
  std::array<AxisBinding, kAxisCount> axes;
  std::map<SDL_GameControllerButton, Action> buttons;
  std::string mappings;  ///< gamecontrollerdb file (absolute), or ""
};

/// The built-in defaults (same as assets/gamepad.yaml).
GamepadConfig DefaultGamepadConfig(GamepadPreset preset = GamepadPreset::kMode2);
/// A raw stick reading in [-1, 1] to the command axis's deflection: the calibration (centre,
/// travel, inversion), then Shape with the axis's own dead zone and expo.
double ShapeAxis(double raw, const GamepadConfig& c, Axis axis);
/// The file text of a config (the format LoadGamepadConfig reads), for `skystop gamepad --write`.
std::string GamepadConfigYaml(const GamepadConfig& c);
/// Loads a gamepad file; throws InputError naming file, line and field.
GamepadConfig LoadGamepadConfig(const std::string& file);
/// The same from the text of a file (`file` names it in messages and anchors a relative
/// mappings path): what `gamepad --write` checks before it writes.
GamepadConfig ParseGamepadConfig(const std::string& text, const std::string& file);

/// Dead zone then expo: |x| <= deadzone gives 0; the rest of the travel is rescaled to
/// (0, 1] and shaped by (1 - expo) u + expo u^3. Odd, monotonic, Shape(+-1) = +-1.
double Shape(double raw, double deadzone, double expo);

/// Which devices to read.
enum class InputMode { kAuto, kGamepad, kKeyboard };
/// Parses "auto" | "gamepad" | "keyboard"; throws InputError naming --input.
InputMode ParseInputMode(const std::string& s);

/// Live devices. Feed it every SDL event (HandleEvent), then call Sample() once per frame.
/// SDL_INIT_GAMECONTROLLER must be initialised by the caller.
class DeviceInput {
 public:
  DeviceInput(const GamepadConfig& config, InputMode mode);
  ~DeviceInput();
  DeviceInput(const DeviceInput&) = delete;
  DeviceInput& operator=(const DeviceInput&) = delete;

  /// Controller hot-plug, buttons and keys.
  void HandleEvent(const SDL_Event& e);
  /// The sticks now (polled) and the actions since the last Sample().
  InputFrame Sample();
  bool has_controller() const { return controller_ != nullptr; }

 private:
  void OpenController(int device_index);
  void KeyAction(SDL_Scancode sc);

  GamepadConfig config_;
  InputMode mode_;
  SDL_GameController* controller_ = nullptr;
  SDL_JoystickID controller_id_ = -1;
  bool used_controller_ = false;  ///< a controller has been flying (its loss means hover)
  bool lost_ = false;             ///< the controller in use went away; hover until it returns
  bool await_neutral_ = false;    ///< back, but its sticks must pass the centre first
  std::set<SDL_Scancode> keys_;   ///< held keys (tracked from events)
  std::vector<Action> pending_;
};

/// A script of timed synthetic input: CSV `t,input,value` (header optional, '#' comments) or
/// YAML `events: [{t: 1.0, input: forward, value: 0.5}, ...]`. `input` is an axis (forward,
/// left, up, yaw: the shaped value, held until changed), an action (confirm, camera, pause,
/// ...; value ignored), or `controller` (0: the controller is pulled out, 1: it is back).
/// t is the script clock: seconds since the first frame, advanced by exactly 1/60 s a frame.
class ScriptInput {
 public:
  /// Loads the file; throws InputError naming file and line.
  explicit ScriptInput(const std::string& file);
  /// Applies every event with t <= clock not yet applied.
  InputFrame Frame(double clock);
  double end_time() const { return events_.empty() ? 0 : events_.back().t; }

 private:
  struct Event {
    double t;
    int kind;  ///< 0 axis, 1 action, 2 controller
    int index;
    double value;
  };
  std::vector<Event> events_;
  size_t next_ = 0;
  Sticks sticks_;
  bool connected_ = true;
};

}  // namespace skystop::game
