#pragma once
// Loads safety::SafetyParams from a YAML file (assets/safety.yaml documents every key).

#include "safety/params.h"

#include <string>

namespace skystop {

/// Every key is optional (defaults from SafetyParams); unknown keys, wrong types and values
/// that fail SafetyParams::Check() throw InputError naming file, line and field.
safety::SafetyParams LoadSafetyParams(const std::string& path);

}  // namespace skystop
