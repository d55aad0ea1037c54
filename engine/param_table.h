#pragma once
// The parameter table: every parameter of the vehicle, the sensor, the safety module (its
// monitor, planner, hand-back rule and limiter) and the operator model, declared once: file
// key, type, unit, range and one-line meaning, beside the struct field that holds it (whose
// initialiser is the default). From it come the loaders of the parameter files (strict:
// unknown keys, wrong types and out-of-range values throw InputError naming file, line and
// field), the `--set SECTION.KEY=VALUE` overrides (interfaces.md section 6), `skystop params`
// (the reference) and `skystop params --write DIR` (the commented files under assets/).
//
// Derived values (the safety module's view of the vehicle: its radius, thrust and tilt
// limits) are declared here too, marked derived, and computed in one place
// (DeriveSafetyFromVehicle); a file or an override that sets one is refused.

#include "engine/faults.h"
#include "engine/override.h"
#include "engine/sensor.h"
#include "engine/vehicle.h"
#include "engine/pilots.h"
#include "safety/params.h"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

namespace skystop {

enum class ParamType { kNumber, kInteger, kBool, kUnsigned, kVector3, kIntList4, kNumberList4 };

/// One parameter. `key` is its path in the section's file ("beta", "control.kp_pos").
struct ParamDecl {
  std::string section;  ///< vehicle | sensor | safety | operator
  std::string key;
  ParamType type = ParamType::kNumber;
  std::string unit;     ///< "" when dimensionless
  double lo = 0, hi = 0;  ///< inclusive range of each value, in the file's unit
  bool lo_open = false;   ///< lo itself excluded (a strictly positive value)
  std::string meaning;
  /// stored = file value * scale_mul / scale_div (degrees in the file, radians in memory).
  double scale_mul = 1, scale_div = 1;
  std::string derived;  ///< non-empty: not a file key; says what it is derived from
  std::string heading;  ///< non-empty: a comment line before it in the written file
  std::function<void*(void*)> field;  ///< the address of the value inside its section struct

  std::string Name() const { return section + "." + key; }
  std::string Expected() const;  ///< "a number in [0, 10] m", "true or false", ...
};

/// Every parameter, in the order of the files (section by section).
const std::vector<ParamDecl>& ParamTable();
/// nullptr when unknown.
const ParamDecl* FindParam(const std::string& section, const std::string& key);
const std::vector<std::string>& ParamSections();

/// Parses and validates `--set` arguments (section, key, type and range; InputError naming
/// the argument otherwise). A key given twice is refused.
/// With flag "--fault", each argument is NAME=VALUE of section "fault" (sensor.dropout=0.5);
/// `allow_faults` also accepts "fault.NAME=VALUE" among others (recorded lists, sweeps).
std::vector<Override> ParseOverrides(const std::vector<std::string>& args, const char* flag = "--set",
                                     bool allow_faults = false);
/// The overrides of one section.
std::vector<Override> OverridesOf(const std::vector<Override>& all, const std::string& section);

/// Section structs from files, with the section's overrides applied after the file (each
/// override is validated like a file value; the cross-field checks run last).
VehicleParams LoadVehicleParams(const std::string& file, const std::vector<Override>& overrides = {});
/// The most rays a sensor may cast per simulated second (rays x rate_hz): 100 times the
/// shipped sensor's.
constexpr double kMaxRaysPerSecond = 2e6;
/// Refuses rays x rate_hz above kMaxRaysPerSecond, naming both and the product.
SensorParams LoadSensorParams(const std::string& file, const std::vector<Override>& overrides = {});
safety::SafetyParams LoadSafetyParams(const std::string& file,
                                      const std::vector<Override>& overrides = {});
/// The operator section read from a pilot file's mapping (whose other keys are `extra`).
OperatorParams ReadOperatorParams(const YAML::Node& root, const std::string& file,
                                  const std::vector<std::string>& extra,
                                  const std::vector<Override>& overrides);

/// The faults among `overrides` (section "fault"); all off when there are none.
Faults LoadFaults(const std::vector<Override>& overrides);

/// The derived safety parameters from the vehicle (the one place they are computed).
void DeriveSafetyFromVehicle(const VehicleParams& v, safety::SafetyParams* s);

/// The value of a parameter in a struct of its section, as file text ("0.3", "[1, 2, 3]").
std::string ParamValueText(const ParamDecl& d, const void* section_struct);
/// The default (the section struct's initialiser), as file text.
std::string ParamDefaultText(const ParamDecl& d);

/// The commented YAML file of a section, every file key at its default.
std::string SectionYaml(const std::string& section);
/// The reference: a Markdown table of every parameter.
std::string ParamReferenceMarkdown();

}  // namespace skystop
