#include "app/game/input.h"

#include "engine/number.h"

#include <nlohmann/json.hpp>

#include "engine/errors.h"
#include "engine/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace skystop::game {
namespace {

constexpr const char* kActionNames[kActionCount] = {
    "camera", "pause", "restart", "safety", "confirm", "cancel", "next",
    "menu_up", "menu_down", "menu_left", "menu_right", "quit", "rewind", "legend", "save_video", "mute",
    "skip_tutorial"};
constexpr const char* kAxisNames[kAxisCount] = {"forward", "left", "up", "yaw"};

double Raw(SDL_GameController* c, const GamepadConfig::AxisBinding& b) {
  if (b.axis == SDL_CONTROLLER_AXIS_INVALID) return 0;
  return std::clamp(SDL_GameControllerGetAxis(c, b.axis) / 32767.0, -1.0, 1.0);
}

}  // namespace

const char* ActionName(Action a) { return kActionNames[static_cast<int>(a)]; }
const char* AxisName(Axis a) { return kAxisNames[static_cast<int>(a)]; }

bool ParseAction(const std::string& s, Action* a) {
  for (int i = 0; i < kActionCount; ++i)
    if (s == kActionNames[i]) {
      *a = static_cast<Action>(i);
      return true;
    }
  return false;
}

bool ParseAxis(const std::string& s, Axis* a) {
  for (int i = 0; i < kAxisCount; ++i)
    if (s == kAxisNames[i]) {
      *a = static_cast<Axis>(i);
      return true;
    }
  return false;
}

bool Sticks::Neutral(double eps) const {
  for (double x : v)
    if (std::abs(x) > eps) return false;
  return true;
}

bool InputFrame::Has(Action a) const { return std::find(actions.begin(), actions.end(), a) != actions.end(); }

double Shape(double raw, double deadzone, double expo) {
  if (!std::isfinite(raw)) return 0;
  const double x = std::clamp(raw, -1.0, 1.0);
  const double m = std::abs(x);
  if (m <= deadzone) return 0;
  const double u = (m - deadzone) / (1.0 - deadzone);
  const double y = (1.0 - expo) * u + expo * u * u * u;
  return std::copysign(std::min(1.0, y), x);
}

double ShapeAxis(double raw, const GamepadConfig& c, Axis axis) {
  const GamepadConfig::AxisBinding& b = c.axes[static_cast<int>(axis)];
  if (!std::isfinite(raw)) return 0;
  const double v = (raw - b.centre) / b.travel;
  return Shape(b.invert ? -v : v, b.deadzone >= 0 ? b.deadzone : c.deadzone, b.expo >= 0 ? b.expo : c.expo);
}

GamepadConfig DefaultGamepadConfig(GamepadPreset preset) {
  GamepadConfig c;
  c.preset = preset;
  auto bind = [&](Axis a, SDL_GameControllerAxis stick) {
    GamepadConfig::AxisBinding& b = c.axes[static_cast<int>(a)];
    b.axis = stick;
    b.invert = true;  // SDL's y grows downwards; a push right is "left" negative, yaw negative
  };
  const bool mode1 = preset == GamepadPreset::kMode1;
  bind(Axis::kForward, mode1 ? SDL_CONTROLLER_AXIS_LEFTY : SDL_CONTROLLER_AXIS_RIGHTY);
  bind(Axis::kLeft, SDL_CONTROLLER_AXIS_RIGHTX);
  bind(Axis::kUp, mode1 ? SDL_CONTROLLER_AXIS_RIGHTY : SDL_CONTROLLER_AXIS_LEFTY);
  bind(Axis::kYaw, SDL_CONTROLLER_AXIS_LEFTX);
  c.buttons = {{SDL_CONTROLLER_BUTTON_Y, Action::kCamera},
               {SDL_CONTROLLER_BUTTON_START, Action::kPause},
               {SDL_CONTROLLER_BUTTON_BACK, Action::kRestart},
               {SDL_CONTROLLER_BUTTON_X, Action::kSafety},
               {SDL_CONTROLLER_BUTTON_A, Action::kConfirm},
               {SDL_CONTROLLER_BUTTON_B, Action::kCancel},
               {SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, Action::kNext},
               {SDL_CONTROLLER_BUTTON_DPAD_UP, Action::kMenuUp},
               {SDL_CONTROLLER_BUTTON_DPAD_DOWN, Action::kMenuDown},
               {SDL_CONTROLLER_BUTTON_DPAD_LEFT, Action::kMenuLeft},
               {SDL_CONTROLLER_BUTTON_DPAD_RIGHT, Action::kMenuRight},
               {SDL_CONTROLLER_BUTTON_LEFTSHOULDER, Action::kRewind},
               {SDL_CONTROLLER_BUTTON_RIGHTSTICK, Action::kLegend},
               {SDL_CONTROLLER_BUTTON_LEFTSTICK, Action::kSaveVideo}};
  return c;
}

/// One command axis of the file's `axes`: an SDL axis name ('-' inverts) or a map with its
/// own calibration (gamepad.yaml documents both).
static void ReadAxisBinding(const YamlReader& a, const char* name, GamepadConfig::AxisBinding* binding) {
  GamepadConfig::AxisBinding& b = *binding;
  auto stick = [&](const YamlReader& where, const char* key) {
    std::string s = where.String(key);
    b.invert = false;
    if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
      b.invert = s[0] == '-';
      s = s.substr(1);
    }
    b.axis = SDL_GameControllerGetAxisFromString(s.c_str());
    if (b.axis == SDL_CONTROLLER_AXIS_INVALID)
      where.Fail(key, "expected an SDL axis name (leftx, lefty, rightx, righty, lefttrigger, "
                      "righttrigger), optionally with a leading '-', got '" + s + "'");
  };
  const YamlReader one = a.Child(name);
  if (one.IsScalar()) {  // "forward: -righty"
    stick(a, name);
    return;
  }
  // "forward: {stick: righty, invert: true, deadzone: 0.1, expo: 0.4, centre: 0.02, travel: 0.95}"
  one.RequireKeys({"stick", "invert", "deadzone", "expo", "centre", "travel"});
  if (one.Has("stick")) stick(one, "stick");
  b.invert = one.Bool("invert", b.invert);
  if (one.Has("deadzone")) {
    b.deadzone = one.NonNegative("deadzone", 0);
    if (b.deadzone > 0.9) one.Fail("deadzone", "expected a fraction in [0, 0.9], got " + std::to_string(b.deadzone));
  }
  if (one.Has("expo")) {
    b.expo = one.NonNegative("expo", 0);
    if (b.expo > 1) one.Fail("expo", "expected a value in [0, 1], got " + std::to_string(b.expo));
  }
  b.centre = one.Number("centre", b.centre);
  if (std::abs(b.centre) > 0.5) one.Fail("centre", "expected a rest reading in [-0.5, 0.5], got " + std::to_string(b.centre));
  b.travel = one.Number("travel", b.travel);
  if (!(b.travel >= 0.2 && b.travel <= 1.0))
    one.Fail("travel", "expected the full-deflection reach in [0.2, 1], got " + std::to_string(b.travel));
}

GamepadConfig LoadGamepadConfig(const std::string& file) { return ParseGamepadConfig(ReadInputFile(file), file); }

GamepadConfig ParseGamepadConfig(const std::string& text, const std::string& file) {
  const YAML::Node root = YamlReader::LoadText(text, file);
  if (!root.IsMap()) throw InputError(InputMessage(file, 1, "", "expected a YAML mapping at the top level"));
  const YamlReader r(root, file);
  r.RequireKeys({"preset", "deadzone", "expo", "axes", "buttons", "mappings"});
  GamepadPreset preset = GamepadPreset::kMode2;
  if (r.Has("preset")) {
    const std::string p = r.String("preset");
    if (p == "mode1") preset = GamepadPreset::kMode1;
    else if (p != "mode2") r.Fail("preset", "expected mode2 or mode1, got '" + p + "'");
  }
  GamepadConfig c = DefaultGamepadConfig(preset);
  c.deadzone = r.NonNegative("deadzone", c.deadzone);
  if (c.deadzone > 0.9) r.Fail("deadzone", "expected a fraction in [0, 0.9], got " + std::to_string(c.deadzone));
  c.expo = r.NonNegative("expo", c.expo);
  if (c.expo > 1) r.Fail("expo", "expected a value in [0, 1], got " + std::to_string(c.expo));
  if (r.Has("axes")) {
    const YamlReader a = r.Child("axes");
    a.RequireKeys({"forward", "left", "up", "yaw"});
    for (int i = 0; i < kAxisCount; ++i) {
      if (!a.Has(kAxisNames[i])) continue;
      ReadAxisBinding(a, kAxisNames[i], &c.axes[i]);
    }
  }
  if (r.Has("buttons")) {
    const YamlReader b = r.Child("buttons");
    b.RequireKeys({"camera", "pause", "restart", "safety", "confirm", "cancel", "next", "menu_up",
                   "menu_down", "menu_left", "menu_right", "quit", "rewind", "legend", "save_video", "mute",
                   "skip_tutorial"});
    for (int i = 0; i < kActionCount; ++i) {
      if (!b.Has(kActionNames[i])) continue;
      const std::string s = b.String(kActionNames[i]);
      const SDL_GameControllerButton btn = SDL_GameControllerGetButtonFromString(s.c_str());
      if (btn == SDL_CONTROLLER_BUTTON_INVALID)
        b.Fail(kActionNames[i], "expected an SDL button name (a, b, x, y, back, start, leftshoulder, "
                                "dpup, ...), got '" + s + "'");
      // The file's binding replaces the default one for this action.
      for (auto it = c.buttons.begin(); it != c.buttons.end();)
        it = it->second == static_cast<Action>(i) ? c.buttons.erase(it) : std::next(it);
      c.buttons[btn] = static_cast<Action>(i);
    }
  }
  if (r.Has("mappings")) {
    std::filesystem::path p = r.String("mappings");
    if (p.is_relative()) p = std::filesystem::path(file).parent_path() / p;
    if (!std::filesystem::exists(p)) r.Fail("mappings", "no such file: " + p.string());
    c.mappings = p.string();
  }
  return c;
}

std::string GamepadConfigYaml(const GamepadConfig& c) {
  std::ostringstream y;
  y.precision(3);
  y << "# Gamepad settings for `skystop play` (written by `skystop gamepad --write`; the format is\n"
       "# assets/gamepad.yaml's). Per axis: the stick, inversion, dead zone, expo, and the calibrated\n"
       "# rest reading (centre) and full-deflection reach (travel).\n";
  y << "preset: " << (c.preset == GamepadPreset::kMode1 ? "mode1" : "mode2") << "\n";
  y << "deadzone: " << c.deadzone << "\nexpo: " << c.expo << "\naxes:\n";
  for (int i = 0; i < kAxisCount; ++i) {
    const GamepadConfig::AxisBinding& b = c.axes[i];
    const char* stick = SDL_GameControllerGetStringForAxis(b.axis);
    y << "  " << kAxisNames[i] << ": {stick: " << (stick ? stick : "leftx") << ", invert: " << (b.invert ? "true" : "false")
      << ", deadzone: " << (b.deadzone >= 0 ? b.deadzone : c.deadzone) << ", expo: " << (b.expo >= 0 ? b.expo : c.expo)
      << ", centre: " << b.centre << ", travel: " << b.travel
      << "}\n";
  }
  y << "buttons:\n";
  for (int i = 0; i < kActionCount; ++i)
    for (const auto& [btn, act] : c.buttons)
      if (act == static_cast<Action>(i)) {
        const char* name = SDL_GameControllerGetStringForButton(btn);
        if (name) y << "  " << kActionNames[i] << ": " << name << "\n";
      }
  // Quoted (a JSON string is a YAML one) and absolute: the reader resolves a relative path
  // against the written file's directory, not the one it was read from.
  if (!c.mappings.empty())
    y << "mappings: " << nlohmann::json(std::filesystem::absolute(c.mappings).string()).dump() << "\n";
  return y.str();
}

InputMode ParseInputMode(const std::string& s) {
  if (s == "auto") return InputMode::kAuto;
  if (s == "gamepad") return InputMode::kGamepad;
  if (s == "keyboard") return InputMode::kKeyboard;
  throw InputError("--input: expected auto, gamepad or keyboard, got '" + s + "'");
}

// ---------------------------------------------------------------------------------------
// Devices.

DeviceInput::DeviceInput(const GamepadConfig& config, InputMode mode) : config_(config), mode_(mode) {
  if (!config_.mappings.empty() && SDL_GameControllerAddMappingsFromFile(config_.mappings.c_str()) < 0)
    throw InputError(config_.mappings + ": cannot load controller mappings: " + SDL_GetError());
  if (mode_ != InputMode::kKeyboard)
    for (int i = 0; i < SDL_NumJoysticks() && !controller_; ++i)
      if (SDL_IsGameController(i)) OpenController(i);
}

DeviceInput::~DeviceInput() {
  if (controller_) SDL_GameControllerClose(controller_);
}

void DeviceInput::OpenController(int device_index) {
  SDL_GameController* c = SDL_GameControllerOpen(device_index);
  if (!c) return;
  controller_ = c;
  controller_id_ = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(c));
  if (lost_) await_neutral_ = true;  // recovery: only after the sticks have been centred
  lost_ = false;
  used_controller_ = true;
}

void DeviceInput::KeyAction(SDL_Scancode sc) {
  switch (sc) {
    case SDL_SCANCODE_SPACE: pending_.push_back(Action::kPause); break;
    case SDL_SCANCODE_R: pending_.push_back(Action::kRestart); break;
    case SDL_SCANCODE_BACKSPACE: pending_.push_back(Action::kRewind); break;
    case SDL_SCANCODE_L: pending_.push_back(Action::kLegend); break;
    case SDL_SCANCODE_V: pending_.push_back(Action::kSaveVideo); break;
    case SDL_SCANCODE_M: pending_.push_back(Action::kMute); break;
    case SDL_SCANCODE_K: pending_.push_back(Action::kSkipTutorial); break;
    case SDL_SCANCODE_TAB:
    case SDL_SCANCODE_C: pending_.push_back(Action::kCamera); break;
    case SDL_SCANCODE_F1: pending_.push_back(Action::kSafety); break;
    case SDL_SCANCODE_RETURN:
    case SDL_SCANCODE_KP_ENTER: pending_.push_back(Action::kConfirm); break;
    case SDL_SCANCODE_ESCAPE: pending_.push_back(Action::kCancel); break;
    case SDL_SCANCODE_N: pending_.push_back(Action::kNext); break;
    case SDL_SCANCODE_UP: pending_.push_back(Action::kMenuUp); break;
    case SDL_SCANCODE_DOWN: pending_.push_back(Action::kMenuDown); break;
    case SDL_SCANCODE_LEFT: pending_.push_back(Action::kMenuLeft); break;
    case SDL_SCANCODE_RIGHT: pending_.push_back(Action::kMenuRight); break;
    default: break;
  }
}

void DeviceInput::HandleEvent(const SDL_Event& e) {
  switch (e.type) {
    case SDL_CONTROLLERDEVICEADDED:
      if (mode_ != InputMode::kKeyboard && !controller_) OpenController(e.cdevice.which);
      break;
    case SDL_CONTROLLERDEVICEREMOVED:
      if (controller_ && e.cdevice.which == controller_id_) {
        SDL_GameControllerClose(controller_);
        controller_ = nullptr;
        controller_id_ = -1;
        lost_ = true;
        await_neutral_ = false;
        // Another controller still plugged in takes over (after centring its sticks).
        for (int i = 0; i < SDL_NumJoysticks() && !controller_; ++i)
          if (SDL_IsGameController(i)) OpenController(i);
      }
      break;
    case SDL_CONTROLLERBUTTONDOWN:
      if (controller_ && e.cbutton.which == controller_id_) {
        const auto it = config_.buttons.find(static_cast<SDL_GameControllerButton>(e.cbutton.button));
        if (it != config_.buttons.end()) pending_.push_back(it->second);
      }
      break;
    case SDL_KEYDOWN:
      if (!e.key.repeat) KeyAction(e.key.keysym.scancode);
      keys_.insert(e.key.keysym.scancode);
      break;
    case SDL_KEYUP:
      keys_.erase(e.key.keysym.scancode);
      break;
    case SDL_WINDOWEVENT:
      if (e.window.event == SDL_WINDOWEVENT_FOCUS_LOST) keys_.clear();
      break;
    case SDL_QUIT:
      pending_.push_back(Action::kQuit);
      break;
    default:
      break;
  }
}

InputFrame DeviceInput::Sample() {
  InputFrame f;
  f.actions.swap(pending_);
  auto held = [&](SDL_Scancode s) { return keys_.count(s) ? 1.0 : 0.0; };
  Sticks kb;
  kb[Axis::kForward] = held(SDL_SCANCODE_W) - held(SDL_SCANCODE_S);
  kb[Axis::kLeft] = held(SDL_SCANCODE_A) - held(SDL_SCANCODE_D);
  kb[Axis::kUp] = held(SDL_SCANCODE_UP) - held(SDL_SCANCODE_DOWN);
  kb[Axis::kYaw] = std::clamp(held(SDL_SCANCODE_LEFT) + held(SDL_SCANCODE_Q) - held(SDL_SCANCODE_RIGHT) -
                                  held(SDL_SCANCODE_E), -1.0, 1.0);
  const bool keyboard_allowed = mode_ != InputMode::kGamepad;
  if (controller_) {
    for (int i = 0; i < kAxisCount; ++i)
      f.sticks.v[i] = ShapeAxis(Raw(controller_, config_.axes[i]), config_, static_cast<Axis>(i));
    f.source = std::string("gamepad (") + (SDL_GameControllerName(controller_) ? SDL_GameControllerName(controller_) : "?") + ")";
    if (await_neutral_) {
      if (f.sticks.Neutral()) {
        await_neutral_ = false;
      } else {
        f.sticks = Sticks{};
        f.sticks_valid = false;
        f.message = "controller back: centre the sticks to take control";
      }
    }
    // Keys still fly when the gamepad is centred (auto mode).
    if (keyboard_allowed && f.sticks_valid && f.sticks.Neutral() && !kb.Neutral()) {
      f.sticks = kb;
      f.source = "keyboard";
    }
    return f;
  }
  if (lost_ && (!keyboard_allowed || kb.Neutral())) {
    f.sticks_valid = false;
    f.source = "none";
    f.message = "CONTROLLER DISCONNECTED - hovering until input returns";
    return f;
  }
  if (lost_) lost_ = false;  // a key press in auto mode: the keyboard takes over
  if (!keyboard_allowed) {
    f.sticks_valid = !used_controller_;
    f.source = "none";
    f.message = "no gamepad found: connect one, or fly with the keyboard (--input keyboard)";
    return f;
  }
  f.sticks = kb;
  f.source = "keyboard";
  return f;
}

// ---------------------------------------------------------------------------------------
// Scripts.

ScriptInput::ScriptInput(const std::string& file) {
  auto add = [&](double t, const std::string& input, double value, const std::string& where) {
    if (!std::isfinite(t) || t < 0) throw InputError(where + ": expected a time >= 0 s");
    if (!events_.empty() && t < events_.back().t)
      throw InputError(where + ": events must be in time order");
    Axis ax;
    Action ac;
    if (ParseAxis(input, &ax)) {
      if (!std::isfinite(value) || std::abs(value) > 1)
        throw InputError(where + ": axis value must be in [-1, 1], got " + std::to_string(value));
      events_.push_back({t, 0, static_cast<int>(ax), value});
    } else if (ParseAction(input, &ac)) {
      events_.push_back({t, 1, static_cast<int>(ac), value});
    } else if (input == "controller") {
      events_.push_back({t, 2, 0, value});
    } else {
      throw InputError(where + ": unknown input '" + input +
                       "' (expected forward, left, up, yaw, controller or an action: confirm, "
                       "camera, pause, restart, safety, cancel, next, menu_up, menu_down, "
                       "menu_left, menu_right, quit)");
    }
  };
  const std::string ext = std::filesystem::path(file).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    const YamlReader r(YamlReader::LoadFile(file), file);
    r.RequireKeys({"events"});
    const YamlReader ev = r.Child("events");
    for (size_t i = 0; i < ev.Size(); ++i) {
      const YamlReader e = ev.At(i);
      e.RequireKeys({"t", "input", "value"});
      add(e.Number("t"), e.String("input"), e.Number("value", 1.0),
          file + ":" + std::to_string(e.Line()));
    }
    return;
  }
  std::istringstream in(ReadInputFile(file));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      const size_t a = cell.find_first_not_of(" \t"), b = cell.find_last_not_of(" \t");
      f.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    const std::string where = file + ":" + std::to_string(n);
    if (f.size() >= 1 && f[0] == "t") continue;  // header
    if (f.size() < 2 || f.size() > 3)
      throw InputError(where + ": expected 't,input,value', got '" + line + "'");
    double t = 0;
    if (!ParseDecimal(f[0], &t)) throw InputError(where + ": column 't': expected a finite number, got '" + f[0] + "'");
    double v = 1.0;
    if (f.size() == 3 && !f[2].empty() && !ParseDecimal(f[2], &v))
      throw InputError(where + ": column 'value': expected a finite number, got '" + f[2] + "'");
    add(t, f[1], v, where);
  }
}

InputFrame ScriptInput::Frame(double clock) {
  InputFrame f;
  f.source = "script";
  for (; next_ < events_.size() && events_[next_].t <= clock + 1e-9; ++next_) {
    const Event& e = events_[next_];
    if (e.kind == 0) sticks_.v[e.index] = e.value;
    else if (e.kind == 1) f.actions.push_back(static_cast<Action>(e.index));
    else connected_ = e.value != 0;
  }
  f.sticks = sticks_;
  if (!connected_) {
    f.sticks = Sticks{};
    f.sticks_valid = false;
    f.message = "CONTROLLER DISCONNECTED - hovering until input returns";
  }
  return f;
}

}  // namespace skystop::game
