#pragma once
// Bad user input is reported once, at the edge, and the program exits 2 (interfaces.md).

#include <stdexcept>
#include <string>

namespace skystop {

/// Thrown for bad user input: a missing or malformed file, an unknown key or flag, a value
/// out of range. what() is the whole message: "FILE:LINE: field 'F': expected ..., got ...".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// Builds the canonical message. line <= 0 omits the line.
std::string InputMessage(const std::string& file, int line, const std::string& field,
                         const std::string& what);

/// Always-on check for programmer errors (not user input): prints and aborts.
#define SKYSTOP_CHECK(cond)                                                     \
  do {                                                                          \
    if (!(cond)) ::skystop::CheckFailed(#cond, __FILE__, __LINE__);             \
  } while (0)
[[noreturn]] void CheckFailed(const char* cond, const char* file, int line);

}  // namespace skystop
