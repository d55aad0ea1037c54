#include "app/game/gamepad_tool.h"

#include "engine/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skystop::game {

PadReading ReadPad(SDL_GameController* pad, const GamepadConfig& config) {
  PadReading r;
  SDL_GameControllerUpdate();
  for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a)
    r.raw[a] = std::clamp(SDL_GameControllerGetAxis(pad, static_cast<SDL_GameControllerAxis>(a)) / 32767.0, -1.0, 1.0);
  for (int i = 0; i < kAxisCount; ++i) {
    const SDL_GameControllerAxis a = config.axes[i].axis;
    r.shaped.v[i] = a == SDL_CONTROLLER_AXIS_INVALID ? 0.0 : ShapeAxis(r.raw[a], config, static_cast<Axis>(i));
  }
  for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b)
    if (SDL_GameControllerGetButton(pad, static_cast<SDL_GameControllerButton>(b)))
      if (const char* n = SDL_GameControllerGetStringForButton(static_cast<SDL_GameControllerButton>(b))) r.buttons.push_back(n);
  return r;
}

std::string FormatReading(const PadReading& r) {
  std::string s;
  char buf[48];
  for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a) {
    std::snprintf(buf, sizeof buf, "%s %+.2f  ", SDL_GameControllerGetStringForAxis(static_cast<SDL_GameControllerAxis>(a)),
                  r.raw[a]);
    s += buf;
  }
  s += "|";
  for (int i = 0; i < kAxisCount; ++i) {
    std::snprintf(buf, sizeof buf, " %s %+.2f", AxisName(static_cast<Axis>(i)), r.shaped.v[i]);
    s += buf;
  }
  s += " | buttons";
  if (r.buttons.empty()) s += " -";
  for (const std::string& b : r.buttons) s += " " + b;
  return s;
}

void Calibrator::Rest(const PadReading& r) {
  for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a) sum_[a] += r.raw[a];
  ++rest_n_;
}

void Calibrator::Move(const PadReading& r) {
  for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a) moves_[a].push_back(r.raw[a]);
}

GamepadConfig Calibrator::Apply(GamepadConfig c) const {
  if (rest_n_ == 0) throw InputError("calibration: no sample with the sticks at rest");
  for (int i = 0; i < kAxisCount; ++i) {
    GamepadConfig::AxisBinding& b = c.axes[i];
    if (b.axis == SDL_CONTROLLER_AXIS_INVALID) continue;
    const double centre = sum_[b.axis] / rest_n_;
    double reach = 0;
    for (double v : moves_[b.axis]) reach = std::max(reach, std::abs(v - centre));
    if (reach < 0.2)
      throw InputError(std::string("calibration: axis ") + AxisName(static_cast<Axis>(i)) + " (stick " +
                       SDL_GameControllerGetStringForAxis(b.axis) +
                       ") hardly moved (reach " + std::to_string(reach) +
                       "): sweep every stick round its full travel, or check the binding; nothing written");
    b.centre = std::clamp(centre, -0.5, 0.5);
    b.travel = std::clamp(reach, 0.2, 1.0);
  }
  return c;
}

SDL_GameController* OpenFirstPad(int wait_ms) {
  const Uint32 until = SDL_GetTicks() + static_cast<Uint32>(std::max(0, wait_ms));
  for (;;) {
    SDL_PumpEvents();
    for (int i = 0; i < SDL_NumJoysticks(); ++i)
      if (SDL_IsGameController(i))
        if (SDL_GameController* c = SDL_GameControllerOpen(i)) return c;
    if (SDL_TICKS_PASSED(SDL_GetTicks(), until)) return nullptr;
    SDL_Delay(20);
  }
}

}  // namespace skystop::game
