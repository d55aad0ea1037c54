#include "engine/errors.h"

#include <cstdio>
#include <cstdlib>

namespace skystop {

std::string InputMessage(const std::string& file, int line, const std::string& field,
                         const std::string& what) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  if (!field.empty()) m += ": field '" + field + "'";
  m += ": " + what;
  return m;
}

void CheckFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "skystop: internal check failed: %s at %s:%d\n", cond, file, line);
  std::abort();
}

}  // namespace skystop
