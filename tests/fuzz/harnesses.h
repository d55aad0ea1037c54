#pragma once
// The fuzz harnesses (issue 13): each feeds one input, as a user's file, to one of the readers
// a user's input reaches. Any InputError is the reader doing its job; anything else (another
// exception, a crash, a sanitizer report, a hang past libFuzzer's -timeout) is a finding.
// The same functions run every file of tests/fuzz/regressions/<target>/ as ordinary tests.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace skystop::fuzz {

void World(const uint8_t* data, size_t size);          ///< a world file (LoadWorld)
void Pilot(const uint8_t* data, size_t size);          ///< a pilot file (MakePilot)
void Params(const uint8_t* data, size_t size);         ///< vehicle, sensor and safety files
void Session(const uint8_t* data, size_t size);        ///< a play session's session.json
void ExperimentDir(const uint8_t* data, size_t size);  ///< experiment.json + trials.csv + stops.csv (report)
void FalsifyDir(const uint8_t* data, size_t size);     ///< falsify.json + cases.csv (falsify --merge)
void Gamepad(const uint8_t* data, size_t size);        ///< a gamepad config (and what --write makes of it)
void Debrief(const uint8_t* data, size_t size);        ///< a play session's debrief.json
void Tutorial(const uint8_t* data, size_t size);       ///< an operator's tutorial.json

/// Target name (the regressions' directory name) -> harness.
struct Target {
  const char* name;
  void (*run)(const uint8_t*, size_t);
};
const std::vector<Target>& Targets();

}  // namespace skystop::fuzz
