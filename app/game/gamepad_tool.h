#pragma once
// `skystop gamepad`: what the pad sends, live (every stick axis raw, the commands they
// make through the config, the buttons held), and a calibration: the sticks at rest give
// each axis's centre, then moved round their full travel its reach, written as a gamepad
// file (GamepadConfigYaml) that `play --gamepad` reads. SDL_INIT_GAMECONTROLLER must be up.

#include "app/game/input.h"

#include <SDL.h>

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace skystop::game {

/// One sample of a pad.
struct PadReading {
  std::array<double, SDL_CONTROLLER_AXIS_MAX> raw{};  ///< every SDL axis, in [-1, 1]
  Sticks shaped;                                      ///< the command axes, through the config
  std::vector<std::string> buttons;                   ///< SDL names of the buttons held
};
PadReading ReadPad(SDL_GameController* pad, const GamepadConfig& config);
/// "leftx +0.02  lefty -0.98 ... | forward +1.00  left ... | buttons a x".
std::string FormatReading(const PadReading& r);

/// Centre and travel per command axis from rest and move samples.
class Calibrator {
 public:
  void Rest(const PadReading& r);  ///< a sample with the sticks let go
  void Move(const PadReading& r);  ///< a sample while the sticks sweep their full travel
  /// The config with each bound axis's centre (mean at rest) and travel (the largest
  /// excursion from it, in [0.2, 1]). Throws InputError naming an axis that never moved
  /// (travel under 0.2: the stick was not swept, or the binding is wrong).
  GamepadConfig Apply(GamepadConfig c) const;

 private:
  std::array<double, SDL_CONTROLLER_AXIS_MAX> sum_{};
  std::array<std::vector<double>, SDL_CONTROLLER_AXIS_MAX> moves_;
  int rest_n_ = 0;
};

/// The first game controller SDL sees (opened), or nullptr; waits up to wait_ms for one to
/// be announced.
SDL_GameController* OpenFirstPad(int wait_ms);

}  // namespace skystop::game
