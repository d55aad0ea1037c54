#include "tests/fuzz/harnesses.h"

#include "app/falsify/report.h"
#include "app/game/game.h"
#include "app/game/input.h"
#include "app/game/session.h"
#include "app/sweep.h"
#include "app/report.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/pilots.h"
#include "engine/world.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace skystop::fuzz {
namespace {

namespace fs = std::filesystem;

// A private directory per process (libFuzzer forks none; -jobs runs processes).
const std::string& Dir() {
  static const std::string d = [] {
    const char* base = std::getenv("TMPDIR");
    std::string t = std::string(base && *base ? base : "/tmp") + "/skystop-fuzz-" + std::to_string(getpid());
    fs::create_directories(t);
    return t;
  }();
  return d;
}

std::string Write(const std::string& name, const uint8_t* data, size_t size) {
  const std::string p = Dir() + "/" + name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                            static_cast<std::streamsize>(size));
  return p;
}

template <typename F>
void Expect(F&& f) {
  try {
    f();
  } catch (const InputError&) {
    // Refused with a message: the reader did its job.
  }
}

}  // namespace

void World(const uint8_t* data, size_t size) {
  const std::string p = Write("world.yaml", data, size);
  Expect([&] { LoadWorld(p, 1); });
}

void Pilot(const uint8_t* data, size_t size) {
  const std::string p = Write("pilot.yaml", data, size);
  Expect([&] { MakePilot(p, 1, VehicleParams{}); });
}

void Params(const uint8_t* data, size_t size) {
  const std::string p = Write("params.yaml", data, size);
  Expect([&] { LoadVehicleParams(p); });
  Expect([&] { LoadSensorParams(p); });
  Expect([&] { LoadSafetyParams(p); });
}

void Session(const uint8_t* data, size_t size) {
  const std::string d = Dir() + "/session";
  fs::create_directories(d);
  Write("session/session.json", data, size);
  static const char kInputs[] = "step,forward,left,up,yaw_rate\n0,0,0,0,0\n";
  Write("session/inputs.csv", reinterpret_cast<const uint8_t*>(kInputs), sizeof kInputs - 1);
  static const char kSummary[] = "{}\n";
  Write("session/summary.json", reinterpret_cast<const uint8_t*>(kSummary), sizeof kSummary - 1);
  Expect([&] { game::LoadSession(d, true); });
}

// Three files in one input, split at lines "----": experiment.json, trials.csv, stops.csv.
void ExperimentDir(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts(3);
  size_t at = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t sep = text.find("\n----\n", at);
    parts[i] = text.substr(at, sep == std::string::npos ? std::string::npos : sep - at);
    if (sep == std::string::npos) break;
    at = sep + 6;
  }
  const char* names[3] = {"experiment.json", "trials.csv", "stops.csv"};
  for (int i = 0; i < 3; ++i)
    Write(names[i], reinterpret_cast<const uint8_t*>(parts[i].data()), parts[i].size());
  Expect([&] {
    const app::ExperimentMeta m = app::ReadMeta(Dir() + "/experiment.json");
    const app::CsvTable t = app::ReadCsv(Dir() + "/trials.csv");
    const app::CsvTable s = app::ReadCsv(Dir() + "/stops.csv");
    app::ValidateCsv(t, "trials.csv", app::TrialCsvColumns());
    app::ValidateCsv(s, "stops.csv", app::StopCsvColumns());
    if (s.Col("stop_s") >= 0) app::ValidateCsv(s, "stops.csv", app::StopCostCsvColumns());
    app::ValidateSweepCells(t, "trials.csv", m);
    app::ValidateSweepCells(s, "stops.csv", m);
    app::CsvTable tt = t, ss = s;
    app::CollapseUnreadAxes(m, &tt);
    app::CollapseUnreadAxes(m, &ss);
    app::ValidatePart(Dir(), m, tt, ss);  // what `report` checks of a part before merging it
    app::SortRows(m, &tt, &ss);
  });
}

// Two files in one input, split at a line "----": falsify.json, cases.csv (falsify --merge).
void FalsifyDir(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const size_t sep = text.find("\n----\n");
  const std::string meta = text.substr(0, sep), cases = sep == std::string::npos ? "" : text.substr(sep + 6);
  Write("falsify.json", reinterpret_cast<const uint8_t*>(meta.data()), meta.size());
  Write("cases.csv", reinterpret_cast<const uint8_t*>(cases.data()), cases.size());
  Expect([&] {
    const app::falsify::FalsifyMeta m = app::falsify::ReadFalsifyMeta(Dir() + "/falsify.json");
    app::CsvTable t = app::ReadCsv(Dir() + "/cases.csv");
    app::falsify::ValidateCases(t, "cases.csv", m);
    app::falsify::SortCaseRows(m.modes, &t);
    app::falsify::CountTotals(t);
  });
}

void Gamepad(const uint8_t* data, size_t size) {
  const std::string p = Write("gamepad.yaml", data, size);
  Expect([&] {
    const game::GamepadConfig c = game::LoadGamepadConfig(p);
    // What `gamepad --write` would write of it must read back.
    game::ParseGamepadConfig(game::GamepadConfigYaml(c), p);
  });
}

void Debrief(const uint8_t* data, size_t size) {
  const std::string p = Write("debrief.json", data, size);
  Expect([&] { game::ReadDebrief(p); });
}

void Tutorial(const uint8_t* data, size_t size) {
  fs::create_directories(Dir() + "/tutorial/ana");
  Write("tutorial/ana/tutorial.json", data, size);
  Expect([&] { game::TutorialDone(Dir() + "/tutorial", "ana"); });
}

const std::vector<Target>& Targets() {
  static const std::vector<Target> t = {{"world", World},     {"pilot", Pilot},
                                        {"params", Params},   {"session", Session},
                                        {"experiment", ExperimentDir}, {"falsify", FalsifyDir},
                                        {"gamepad", Gamepad}, {"debrief", Debrief},
                                        {"tutorial", Tutorial}};
  return t;
}

}  // namespace skystop::fuzz
