// `skystop gamepad`: shows what the pad sends (every axis raw, the commands they make, the
// buttons held) and calibrates it: --calibrate takes the sticks at rest, then swept round
// their full travel, and --write FILE saves the result as a gamepad file for `play --gamepad`.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/game/gamepad_tool.h"
#include "app/game/input.h"
#include "app/io.h"
#include "engine/assets.h"
#include "engine/errors.h"

#include <SDL.h>

#include <cstdio>
#include <unistd.h>
#include <memory>
#include <string>

namespace skystop::app {
namespace {

struct GamepadOptions {
  std::string gamepad, preset, write;
  bool calibrate = false;
  double seconds = 0, rest = 2, move = 6, wait = 2;
};

/// The sticks at rest for --rest seconds, then swept for --move: each bound axis's centre
/// and travel (Calibrator), printed.
game::GamepadConfig Calibrate(const GamepadOptions& o, SDL_GameController* pad, game::GamepadConfig cfg) {
    game::Calibrator cal;
    // Samples every 10 ms for `seconds`, each into `take`.
    auto sample = [&](double seconds, const char* say, void (game::Calibrator::*take)(const game::PadReading&)) {
      std::printf("%s (%.0f s)\n", say, seconds);
      std::fflush(stdout);
      for (Uint32 end = SDL_GetTicks() + static_cast<Uint32>(seconds * 1000); !SDL_TICKS_PASSED(SDL_GetTicks(), end);
           SDL_Delay(10)) {
        ThrowIfInterrupted();
        (cal.*take)(game::ReadPad(pad, cfg));
      }
    };
    sample(o.rest, "calibration 1/2: let go of both sticks", &game::Calibrator::Rest);
    sample(o.move, "calibration 2/2: sweep both sticks slowly round their full travel, corner to corner",
           &game::Calibrator::Move);
    cfg = cal.Apply(cfg);
    for (int i = 0; i < game::kAxisCount; ++i)
      std::printf("  %-7s stick %-6s centre %+.3f  travel %.3f\n", game::AxisName(static_cast<game::Axis>(i)),
                  SDL_GameControllerGetStringForAxis(cfg.axes[i].axis), cfg.axes[i].centre, cfg.axes[i].travel);
  return cfg;
}

int Gamepad(const GamepadOptions& o) {
  try {
    if (!(o.seconds >= 0 && o.seconds <= 3600)) throw InputError("--seconds: expected seconds in [0, 3600] (0: until Ctrl-C)");
    if (!(o.rest >= 0.5 && o.rest <= 60)) throw InputError("--rest: expected seconds in [0.5, 60]");
    if (!(o.move >= 1 && o.move <= 120)) throw InputError("--move: expected seconds in [1, 120]");
    if (!(o.wait >= 0 && o.wait <= 60)) throw InputError("--wait: expected seconds in [0, 60]");
    if (!o.write.empty()) {
      RequireExtension(o.write, "--write", ".yaml", "a gamepad file");
      if (const std::string bad = OutputTargetProblem(o.write); !bad.empty()) throw InputError("--write " + o.write + ": " + bad);
    }
    game::GamepadConfig cfg = game::LoadGamepadConfig(o.gamepad.empty() ? AssetPath("gamepad.yaml") : o.gamepad);
    if (!o.preset.empty()) {
      if (o.preset != "mode1" && o.preset != "mode2") throw InputError("--preset: expected mode1 or mode2, got '" + o.preset + "'");
      const game::GamepadConfig p = game::DefaultGamepadConfig(o.preset == "mode1" ? game::GamepadPreset::kMode1
                                                                                   : game::GamepadPreset::kMode2);
      cfg.preset = p.preset;
      cfg.axes = p.axes;  // the layout; dead zone, expo and buttons stay the file's
    }
    auto write = [&] {
      // Read back before anything is written: a calibration its own reader refuses (a rest
      // reading beyond 0.5, say) is refused here, and the file is left as it was.
      const std::string yaml = game::GamepadConfigYaml(cfg);
      try {
        game::ParseGamepadConfig(yaml, o.write);
      } catch (const InputError& e) {
        throw InputError(std::string("--write: the settings would not load back, nothing written: ") + e.what());
      }
      WriteFileAtomic(o.write, yaml);
      std::printf("written %s (skystop play --gamepad %s)\n", o.write.c_str(), o.write.c_str());
    };
    if (!o.write.empty() && !o.calibrate && o.seconds == 0) {  // a preset or a copy: no pad needed
      write();
      return 0;
    }
    if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS) != 0)
      throw std::runtime_error(std::string("SDL init failed: ") + SDL_GetError());
    struct SdlQuit {
      ~SdlQuit() { SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS); }
    } sdl_quit;
    if (!cfg.mappings.empty() && SDL_GameControllerAddMappingsFromFile(cfg.mappings.c_str()) < 0)
      throw InputError(cfg.mappings + ": cannot load controller mappings: " + SDL_GetError());
    SDL_GameController* pad = game::OpenFirstPad(static_cast<int>(o.wait * 1000));
    if (!pad) {
      std::fprintf(stderr,
                   "skystop gamepad: no game controller found (SDL sees %d joystick%s, none a known game controller): "
                   "plug one in, or give its mapping in the gamepad file's `mappings`\n",
                   SDL_NumJoysticks(), SDL_NumJoysticks() == 1 ? "" : "s");
      return 1;
    }
    struct Close {
      SDL_GameController* p;
      ~Close() { SDL_GameControllerClose(p); }
    } close{pad};
    std::printf("gamepad: %s (preset %s)\n", SDL_GameControllerName(pad) ? SDL_GameControllerName(pad) : "?",
                cfg.preset == game::GamepadPreset::kMode1 ? "mode1" : "mode2");
    if (o.calibrate) cfg = Calibrate(o, pad, cfg);
    // Live: a line every 0.1 s until --seconds (0: until Ctrl-C).
    const bool tty = isatty(fileno(stdout));
    const Uint32 start = SDL_GetTicks();
    const bool live = o.seconds > 0 || o.write.empty();
    while (live && (o.seconds == 0 || !SDL_TICKS_PASSED(SDL_GetTicks(), start + static_cast<Uint32>(o.seconds * 1000)))) {
      if (Interrupted()) break;
      const std::string line = game::FormatReading(game::ReadPad(pad, cfg));
      std::printf(tty ? "\r%s   " : "%s\n", line.c_str());
      std::fflush(stdout);
      SDL_Delay(100);
    }
    if (tty && live) std::printf("\n");
    if (!o.write.empty()) write();
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop gamepad: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterGamepad(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<GamepadOptions>();
  CLI::App* sub = root.add_subcommand("gamepad", "Show what the gamepad sends, calibrate it, and write a gamepad file");
  sub->add_option("--gamepad", o->gamepad, "gamepad settings to start from (default assets/gamepad.yaml)");
  sub->add_option("--preset", o->preset, "stick layout: mode2 (left stick climb/yaw) or mode1 (left stick forward/yaw)");
  sub->add_flag("--calibrate", o->calibrate, "measure each stick's rest reading and full travel");
  sub->add_option("--rest", o->rest, "calibration: seconds with the sticks let go")->check(DecimalCheck())->capture_default_str();
  sub->add_option("--move", o->move, "calibration: seconds sweeping the sticks")->check(DecimalCheck())->capture_default_str();
  sub->add_option("--seconds", o->seconds, "show the live readings this long (0: until Ctrl-C; with --calibrate --write: none)")->check(DecimalCheck());
  sub->add_option("--wait", o->wait, "seconds to wait for a controller to appear")->check(DecimalCheck())->capture_default_str();
  sub->add_option("--write", o->write, "write the (calibrated) settings to this .yaml file");
  sub->footer("Example: skystop gamepad                      (live axes and buttons; Ctrl-C ends)\n"
              "         skystop gamepad --calibrate --write my-pad.yaml && skystop play --gamepad my-pad.yaml\n"
              "         skystop gamepad --preset mode1 --write mode1.yaml");
  commands->push_back({sub, [o] { return Gamepad(*o); }});
}

}  // namespace skystop::app
