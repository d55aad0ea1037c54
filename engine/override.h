#pragma once
// One `--set SECTION.KEY=VALUE` (interfaces.md section 6), parsed and validated against the
// parameter table (engine/param_table.h: ParseOverrides).

#include <string>
#include <vector>

namespace skystop {

struct Override {
  std::string section, key;
  /// The value in canonical file text ("0.25", "true", "[10, 40, 30, 20]"); also valid JSON.
  std::string value;
  std::string Name() const { return section + "." + key; }
  std::string Text() const { return Name() + "=" + value; }
};

using Overrides = std::vector<Override>;

}  // namespace skystop
