// Real SDL input through SDL's virtual joystick (no hardware, no display): the Mode-2 axes
// reach the right StickCommand fields, the dead zone and expo behave, buttons give actions,
// and a controller pulled out mid-flight hovers the vehicle until it is back and centred.
#include "app/game/game.h"
#include "app/game/gamepad_tool.h"
#include "app/game/input.h"
#include "engine/errors.h"

#include <SDL.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace skystop::game {
namespace {

class VirtualPad : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SDL_Init(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS), 0) << SDL_GetError();
  }
  void TearDown() override {
    Detach();
    SDL_Quit();
  }
  void Attach() {
    index_ = SDL_JoystickAttachVirtual(SDL_JOYSTICK_TYPE_GAMECONTROLLER, SDL_CONTROLLER_AXIS_MAX,
                                       SDL_CONTROLLER_BUTTON_MAX, 0);
    ASSERT_GE(index_, 0) << SDL_GetError();
    joy_ = SDL_JoystickOpen(index_);
    ASSERT_NE(joy_, nullptr) << SDL_GetError();
  }
  void Detach() {
    if (!joy_) return;
    const SDL_JoystickID id = SDL_JoystickInstanceID(joy_);
    SDL_JoystickClose(joy_);
    joy_ = nullptr;
    for (int i = 0; i < SDL_NumJoysticks(); ++i)
      if (SDL_JoystickGetDeviceInstanceID(i) == id) SDL_JoystickDetachVirtual(i);
  }
  // Sets an SDL axis to a fraction of full travel (+1 = 32767).
  void SetAxis(SDL_GameControllerAxis a, double v) {
    SDL_JoystickSetVirtualAxis(joy_, a, static_cast<Sint16>(std::lround(std::clamp(v, -1.0, 1.0) * 32767)));
  }
  void Centre() {
    for (int a = 0; a < SDL_CONTROLLER_AXIS_MAX; ++a) SetAxis(static_cast<SDL_GameControllerAxis>(a), 0);
  }
  void Press(SDL_GameControllerButton b, DeviceInput* dev) {
    SDL_JoystickSetVirtualButton(joy_, b, 1);
    Pump(dev);
    SDL_JoystickSetVirtualButton(joy_, b, 0);
    Pump(dev);
  }
  void Pump(DeviceInput* dev) {
    SDL_JoystickUpdate();
    SDL_Event e;
    while (SDL_PollEvent(&e)) dev->HandleEvent(e);
  }
  InputFrame Sample(DeviceInput* dev) {
    Pump(dev);
    return dev->Sample();
  }

  int index_ = -1;
  SDL_Joystick* joy_ = nullptr;
};

TEST(Shape, DeadZoneExpoOddMonotonicAndFullScale) {
  for (double dz : {0.0, 0.08, 0.2})
    for (double ex : {0.0, 0.35, 1.0}) {
      EXPECT_DOUBLE_EQ(Shape(1.0, dz, ex), 1.0);
      EXPECT_DOUBLE_EQ(Shape(-1.0, dz, ex), -1.0);
      EXPECT_EQ(Shape(0.999 * dz, dz, ex), 0.0);
      double prev = -2;
      for (int i = -100; i <= 100; ++i) {
        const double x = i / 100.0;
        const double y = Shape(x, dz, ex);
        EXPECT_GE(y, prev);
        EXPECT_DOUBLE_EQ(y, -Shape(-x, dz, ex));
        EXPECT_LE(std::abs(y), std::abs(x) + 1e-12);  // never amplifies
        prev = y;
      }
    }
  // Expo softens the centre: half stick gives less than half command.
  EXPECT_NEAR(Shape(0.5, 0.0, 0.0), 0.5, 1e-12);
  EXPECT_NEAR(Shape(0.5, 0.0, 1.0), 0.125, 1e-12);
  EXPECT_NEAR(Shape(0.54, 0.08, 0.0), 0.5, 1e-12);  // the rest of the travel is rescaled
}

TEST(GamepadConfig, AssetFileLoadsAndBadValuesNameTheField) {
  const GamepadConfig c = LoadGamepadConfig(std::string(SKYSTOP_ASSETS_DIR) + "/gamepad.yaml");
  EXPECT_NEAR(c.deadzone, 0.08, 1e-12);
  EXPECT_EQ(c.axes[static_cast<int>(Axis::kForward)].axis, SDL_CONTROLLER_AXIS_RIGHTY);
  EXPECT_TRUE(c.axes[static_cast<int>(Axis::kForward)].invert);
  EXPECT_EQ(c.buttons.at(SDL_CONTROLLER_BUTTON_Y), Action::kCamera);
  const std::string bad = ::testing::TempDir() + "/bad_gamepad.yaml";
  std::ofstream(bad) << "deadzone: 0.1\naxes:\n  forward: -rightz\n";
  try {
    LoadGamepadConfig(bad);
    FAIL() << "expected an InputError";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_gamepad.yaml:3"), std::string::npos) << m;
    EXPECT_NE(m.find("forward"), std::string::npos) << m;
  }
}

TEST_F(VirtualPad, Mode2AxesMapToTheRightCommands) {
  Attach();
  GamepadConfig cfg = DefaultGamepadConfig();
  cfg.expo = 0;
  DeviceInput dev(cfg, InputMode::kAuto);
  Pump(&dev);
  ASSERT_TRUE(dev.has_controller());
  TeleopParams tp;
  struct Case {
    SDL_GameControllerAxis axis;
    double raw;
    double forward, left, up, yaw;
  } cases[] = {
      {SDL_CONTROLLER_AXIS_RIGHTY, -1, 3.0, 0, 0, 0},  // right stick pushed away: forward
      {SDL_CONTROLLER_AXIS_RIGHTY, 1, -3.0, 0, 0, 0},
      {SDL_CONTROLLER_AXIS_RIGHTX, 1, 0, -3.0, 0, 0},  // right stick to the right: move right
      {SDL_CONTROLLER_AXIS_LEFTY, -1, 0, 0, tp.vertical_speed, 0},  // left stick up: climb
      {SDL_CONTROLLER_AXIS_LEFTX, 1, 0, 0, 0, -tp.yaw_rate},        // left stick right: yaw right
      {SDL_CONTROLLER_AXIS_LEFTX, -1, 0, 0, 0, tp.yaw_rate},
  };
  for (const Case& c : cases) {
    Centre();
    SetAxis(c.axis, c.raw);
    const InputFrame f = Sample(&dev);
    ASSERT_TRUE(f.sticks_valid);
    EXPECT_NE(f.source.find("gamepad"), std::string::npos);
    const StickCommand s = ScaleSticks(f.sticks, tp, 3.0);
    EXPECT_NEAR(s.forward, c.forward, 1e-3) << SDL_GameControllerGetStringForAxis(c.axis) << " " << c.raw;
    EXPECT_NEAR(s.left, c.left, 1e-3) << SDL_GameControllerGetStringForAxis(c.axis) << " " << c.raw;
    EXPECT_NEAR(s.up, c.up, 1e-3) << SDL_GameControllerGetStringForAxis(c.axis) << " " << c.raw;
    EXPECT_NEAR(s.yaw_rate, c.yaw, 1e-3) << SDL_GameControllerGetStringForAxis(c.axis) << " " << c.raw;
  }
}

TEST_F(VirtualPad, DeadZoneAndExpoThroughTheDevice) {
  Attach();
  GamepadConfig cfg = DefaultGamepadConfig();
  cfg.deadzone = 0.1;
  cfg.expo = 0.5;
  DeviceInput dev(cfg, InputMode::kGamepad);
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -0.09);  // inside the dead zone
  EXPECT_EQ(Sample(&dev).sticks[Axis::kForward], 0.0);
  for (double raw : {0.2, 0.5, 0.8, 1.0}) {
    SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -raw);
    const double got = Sample(&dev).sticks[Axis::kForward];
    EXPECT_NEAR(got, Shape(std::lround(raw * 32767) / 32767.0, 0.1, 0.5), 1e-9) << raw;
    EXPECT_LT(got, raw + 1e-9);
  }
}

TEST_F(VirtualPad, ButtonsGiveActions) {
  Attach();
  DeviceInput dev(DefaultGamepadConfig(), InputMode::kAuto);
  Pump(&dev);
  Press(SDL_CONTROLLER_BUTTON_Y, &dev);
  Press(SDL_CONTROLLER_BUTTON_START, &dev);
  const InputFrame f = dev.Sample();
  ASSERT_EQ(f.actions.size(), 2u);
  EXPECT_EQ(f.actions[0], Action::kCamera);
  EXPECT_EQ(f.actions[1], Action::kPause);
  EXPECT_TRUE(dev.Sample().actions.empty());
}

TEST_F(VirtualPad, PulledOutMidFlightHoversThenRecoversAfterCentring) {
  GameOptions go;
  go.countdown = 0.5;
  Game game(go);
  Attach();
  DeviceInput dev(DefaultGamepadConfig(), InputMode::kAuto);
  Pump(&dev);
  Press(SDL_CONTROLLER_BUTTON_A, &dev);  // start
  const double frame = 1.0 / 60;
  game.Update(Sample(&dev), frame);
  ASSERT_EQ(game.phase(), Phase::kCountdown);
  for (int i = 0; i < 40 && game.phase() != Phase::kFlight; ++i) game.Update(Sample(&dev), frame);
  ASSERT_EQ(game.phase(), Phase::kFlight);
  // Fly forward at full stick for 1 s.
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -1);
  for (int i = 0; i < 60; ++i) game.Update(Sample(&dev), frame);
  ASSERT_EQ(game.phase(), Phase::kFlight);
  EXPECT_NEAR(game.trial()->last_stick().forward, go.max_speed, 1e-9);
  EXPECT_GT(game.trial()->body().v_W.norm(), 1.0);

  // Pull it out: zero command (hover) and a message, for as long as it is gone.
  Detach();
  InputFrame f;
  for (int i = 0; i < 150; ++i) {
    f = Sample(&dev);
    game.Update(f, frame);
  }
  ASSERT_EQ(game.phase(), Phase::kFlight);
  EXPECT_FALSE(f.sticks_valid);
  EXPECT_NE(f.message.find("DISCONNECTED"), std::string::npos);
  const StickCommand& hover = game.trial()->last_stick();
  EXPECT_EQ(hover.forward, 0.0);
  EXPECT_EQ(hover.left, 0.0);
  EXPECT_EQ(hover.up, 0.0);
  EXPECT_EQ(hover.yaw_rate, 0.0);
  EXPECT_LT(game.trial()->body().v_W.norm(), 0.3);  // it has come (nearly) to rest
  render::Scene scene;
  game.BuildFrame(320, 180, &scene);
  bool shown = false;
  for (const std::string& l : game.hud()) shown |= l.find("DISCONNECTED") != std::string::npos;
  EXPECT_TRUE(shown);

  // Plugged back with the stick still pushed: not yet (no lurch), until it is centred.
  Attach();
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -1);
  f = Sample(&dev);
  game.Update(f, frame);
  EXPECT_FALSE(f.sticks_valid);
  EXPECT_EQ(game.trial()->last_stick().forward, 0.0);
  Centre();
  f = Sample(&dev);
  game.Update(f, frame);
  EXPECT_TRUE(f.sticks_valid);
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -1);
  for (int i = 0; i < 30; ++i) game.Update(Sample(&dev), frame);
  EXPECT_NEAR(game.trial()->last_stick().forward, go.max_speed, 1e-9);
  EXPECT_TRUE(Sample(&dev).message.empty());
}

TEST(Keyboard, KeysFlyWhenNoControllerIsInUse) {
  ASSERT_EQ(SDL_Init(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS), 0);
  DeviceInput dev(DefaultGamepadConfig(), InputMode::kKeyboard);
  auto key = [&](SDL_Scancode sc, bool down) {
    SDL_Event e{};
    e.type = down ? SDL_KEYDOWN : SDL_KEYUP;
    e.key.keysym.scancode = sc;
    dev.HandleEvent(e);
  };
  key(SDL_SCANCODE_W, true);
  key(SDL_SCANCODE_D, true);
  key(SDL_SCANCODE_UP, true);
  key(SDL_SCANCODE_Q, true);
  key(SDL_SCANCODE_TAB, true);
  InputFrame f = dev.Sample();
  EXPECT_EQ(f.source, "keyboard");
  EXPECT_EQ(f.sticks[Axis::kForward], 1.0);
  EXPECT_EQ(f.sticks[Axis::kLeft], -1.0);
  EXPECT_EQ(f.sticks[Axis::kUp], 1.0);
  EXPECT_EQ(f.sticks[Axis::kYaw], 1.0);
  EXPECT_TRUE(f.Has(Action::kCamera));
  EXPECT_TRUE(f.Has(Action::kMenuUp));
  key(SDL_SCANCODE_W, false);
  key(SDL_SCANCODE_S, true);
  f = dev.Sample();
  EXPECT_EQ(f.sticks[Axis::kForward], -1.0);
  EXPECT_TRUE(f.actions.empty());
  SDL_Quit();
}

}  // namespace
}  // namespace skystop::game

namespace skystop::game {
namespace {

// Mode 1 through the device: the left stick flies forward, the right stick climbs.
TEST_F(VirtualPad, Mode1PresetPutsForwardOnTheLeftStick) {
  Attach();
  GamepadConfig cfg = DefaultGamepadConfig(GamepadPreset::kMode1);
  cfg.expo = 0;
  DeviceInput dev(cfg, InputMode::kGamepad);
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_LEFTY, -1);
  InputFrame f = Sample(&dev);
  EXPECT_NEAR(f.sticks[Axis::kForward], 1.0, 1e-3);
  EXPECT_NEAR(f.sticks[Axis::kUp], 0.0, 1e-9);
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, -1);
  f = Sample(&dev);
  EXPECT_NEAR(f.sticks[Axis::kUp], 1.0, 1e-3);
  EXPECT_NEAR(f.sticks[Axis::kForward], 0.0, 1e-9);
}

// Per-axis calibration through the device: an off-centre stick reads 0 at rest, its short
// travel reaches full command, its own dead zone and inversion apply to it alone.
TEST_F(VirtualPad, PerAxisCentreTravelDeadZoneAndInversion) {
  Attach();
  GamepadConfig cfg = DefaultGamepadConfig();
  GamepadConfig::AxisBinding& fwd = cfg.axes[static_cast<int>(Axis::kForward)];
  fwd.centre = 0.06;
  fwd.travel = 0.8;
  fwd.deadzone = 0.02;
  fwd.expo = 0;
  cfg.axes[static_cast<int>(Axis::kYaw)].invert = false;
  DeviceInput dev(cfg, InputMode::kGamepad);
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.06);  // at rest, off centre
  EXPECT_EQ(Sample(&dev).sticks[Axis::kForward], 0.0);
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.06 - 0.8);  // its full travel (pushed away)
  EXPECT_NEAR(Sample(&dev).sticks[Axis::kForward], 1.0, 1e-3);
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.06 - 0.4);  // half of it: past its own small dead zone
  EXPECT_NEAR(Sample(&dev).sticks[Axis::kForward], (0.5 - 0.02) / 0.98, 2e-3);
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_LEFTX, 1);  // yaw not inverted any more: right is +yaw
  EXPECT_GT(Sample(&dev).sticks[Axis::kYaw], 0.99);
}

// The calibration `skystop gamepad --calibrate` runs, on the virtual pad: rest then sweep
// give centre and travel; the written file reads back the same; an axis never swept is
// named and nothing is produced.
TEST_F(VirtualPad, CalibrationMeasuresCentreAndTravelAndItsFileReadsBack) {
  Attach();
  SDL_GameController* pad = OpenFirstPad(500);
  ASSERT_NE(pad, nullptr);
  GamepadConfig cfg = DefaultGamepadConfig();
  Calibrator cal;
  Centre();
  SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.05);
  SetAxis(SDL_CONTROLLER_AXIS_LEFTX, -0.03);
  for (int i = 0; i < 20; ++i) cal.Rest(ReadPad(pad, cfg));
  Calibrator unswept = cal;
  for (int i = 0; i <= 40; ++i) {
    const double u = -1 + i / 20.0;
    SetAxis(SDL_CONTROLLER_AXIS_RIGHTY, 0.05 + 0.85 * u);
    SetAxis(SDL_CONTROLLER_AXIS_RIGHTX, 0.9 * u);
    SetAxis(SDL_CONTROLLER_AXIS_LEFTY, u);
    SetAxis(SDL_CONTROLLER_AXIS_LEFTX, -0.03 + 0.7 * u);
    cal.Move(ReadPad(pad, cfg));
  }
  const GamepadConfig out = cal.Apply(cfg);
  const GamepadConfig::AxisBinding& fwd = out.axes[static_cast<int>(Axis::kForward)];
  EXPECT_NEAR(fwd.centre, 0.05, 1e-3);
  EXPECT_NEAR(fwd.travel, 0.85, 2e-3);
  EXPECT_NEAR(out.axes[static_cast<int>(Axis::kYaw)].centre, -0.03, 1e-3);
  EXPECT_NEAR(out.axes[static_cast<int>(Axis::kYaw)].travel, 0.7, 2e-3);
  EXPECT_NEAR(ShapeAxis(0.05, out, Axis::kForward), 0.0, 1e-12);     // rest reads as centred
  EXPECT_NEAR(ShapeAxis(0.05 - 0.85, out, Axis::kForward), 1.0, 1e-4);  // full travel as full stick (16-bit readings)
  const std::string path = ::testing::TempDir() + "/calibrated-pad.yaml";
  std::ofstream(path) << GamepadConfigYaml(out);
  const GamepadConfig back = LoadGamepadConfig(path);
  for (int i = 0; i < kAxisCount; ++i) {
    EXPECT_EQ(back.axes[i].axis, out.axes[i].axis);
    EXPECT_EQ(back.axes[i].invert, out.axes[i].invert);
    EXPECT_NEAR(back.axes[i].centre, out.axes[i].centre, 1e-3);
    EXPECT_NEAR(back.axes[i].travel, out.axes[i].travel, 1e-3);
  }
  EXPECT_EQ(back.buttons, out.buttons);
  try {
    unswept.Apply(cfg);
    ADD_FAILURE() << "an axis that never moved was calibrated";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hardly moved"), std::string::npos) << e.what();
  }
  SDL_GameControllerClose(pad);
}

TEST(GamepadConfig, PerAxisFieldsAndPresetsAreCheckedNamingTheField) {
  const std::string dir = ::testing::TempDir();
  auto load_error = [&](const std::string& text) {
    const std::string f = dir + "/pad-bad.yaml";
    std::ofstream(f) << text;
    try {
      LoadGamepadConfig(f);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  EXPECT_NE(load_error("axes:\n  forward: {stick: righty, travel: 5}\n").find("axes.forward.travel"), std::string::npos);
  EXPECT_NE(load_error("axes:\n  forward: {stick: sideways}\n").find("axes.forward.stick"), std::string::npos);
  EXPECT_NE(load_error("axes:\n  forward: {stick: righty, spin: 1}\n").find("spin"), std::string::npos);
  EXPECT_NE(load_error("preset: mode7\n").find("preset"), std::string::npos);
  EXPECT_EQ(load_error("preset: mode1\naxes:\n  yaw: {invert: false, deadzone: 0.2}\n"), "loaded");
  const std::string f = dir + "/pad-ok.yaml";
  std::ofstream(f) << "preset: mode1\naxes:\n  yaw: {invert: false, deadzone: 0.2}\n";
  const GamepadConfig c = LoadGamepadConfig(f);
  EXPECT_EQ(c.axes[static_cast<int>(Axis::kForward)].axis, SDL_CONTROLLER_AXIS_LEFTY);
  EXPECT_EQ(c.axes[static_cast<int>(Axis::kYaw)].axis, SDL_CONTROLLER_AXIS_LEFTX);
  EXPECT_FALSE(c.axes[static_cast<int>(Axis::kYaw)].invert);
  EXPECT_NEAR(ShapeAxis(0.15, c, Axis::kYaw), 0.0, 1e-12);  // its own dead zone
}

}  // namespace
}  // namespace skystop::game

namespace skystop::game {
namespace {

// What `gamepad --write` writes must read back wherever it is written: a mappings path
// relative to the file it came from used to be written as given (and then resolved against
// the new file's directory: "no such file"), and one with ": " or "#" broke the YAML.
TEST(GamepadConfig, WhatWriteWritesReadsBackElsewhere) {
  const std::string from = ::testing::TempDir() + "/pad from # dir";
  std::filesystem::create_directories(from);
  std::ofstream(from + "/maps: a # b.txt") << "\n";
  std::ofstream(from + "/pad.yaml") << "preset: mode1\nmappings: \"maps: a # b.txt\"\n";
  const GamepadConfig c = LoadGamepadConfig(from + "/pad.yaml");
  const std::string elsewhere = ::testing::TempDir() + "/elsewhere/pad.yaml";
  const GamepadConfig back = ParseGamepadConfig(GamepadConfigYaml(c), elsewhere);
  EXPECT_EQ(std::filesystem::canonical(back.mappings), std::filesystem::canonical(c.mappings));
  // A configuration its reader refuses (a rest reading beyond 0.5) is refused from its text.
  GamepadConfig bad = c;
  bad.axes[0].centre = 0.7;
  EXPECT_THROW(ParseGamepadConfig(GamepadConfigYaml(bad), elsewhere), InputError);
  // The one number grammar: a hex dead zone is not a number.
  EXPECT_THROW(ParseGamepadConfig("deadzone: 0x1p-3\n", elsewhere), InputError);
}

}  // namespace
}  // namespace skystop::game
