#pragma once
// Bad user input is reported once, at the edge, and the program exits 2 (interfaces.md).

#include <stdexcept>
#include <string>
#include <vector>

namespace skystop {

/// `message` with every control character but the line break and tab, every Unicode format
/// character and every byte that is not UTF-8 written as an escape (\x1B, \u{202E}, \xFF):
/// what a message may quote of a file, fit for a terminal.
std::string TerminalSafe(const std::string& message);

/// Thrown for bad user input: a missing or malformed file, an unknown key or flag, a value
/// out of range. what() is the whole message: "FILE:LINE: field 'F': expected ..., got ...",
/// made TerminalSafe (it quotes what the file held).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(TerminalSafe(message)) {}
};

/// Thrown when an output cannot be written (a full disk, an I/O error, a quota): what() is
/// "cannot write FILE (CAUSE)"; the file it was replacing, if any, is left as it was. main()
/// prints it once and exits kExitWriteFailed.
class WriteError : public std::runtime_error {
 public:
  explicit WriteError(const std::string& message) : std::runtime_error(message) {}
};
/// The exit code of a command whose output could not be written (docs/robustness.md).
constexpr int kExitWriteFailed = 3;

/// Builds the canonical message. line <= 0 omits the line.
std::string InputMessage(const std::string& file, int line, const std::string& field,
                         const std::string& what);

/// The largest input file any command reads (a world, a pilot, a parameter file, a session
/// file, a CSV of an experiment directory): 256 MiB.
constexpr long long kMaxInputBytes = 256ll << 20;

/// Reads a whole input file: it must exist, be a regular file (not a device, a FIFO or a
/// directory: `--world /dev/zero` would read for ever) and hold at most max_bytes. Throws
/// InputError naming the file otherwise. The one way input files are read.
std::string ReadInputFile(const std::string& path, long long max_bytes = kMaxInputBytes);

/// The byte offset of the first byte of `text` that is not valid UTF-8 (a bad lead or
/// continuation byte, a cut sequence, an overlong form, a surrogate, beyond U+10FFFF), or
/// std::string::npos when it all is.
size_t FirstInvalidUtf8(const std::string& text);
/// The 1-based line of byte `offset` of `text`.
int LineOf(const std::string& text, size_t offset);

/// "" when an output may be renamed over `path`: nothing is there, or a regular file. Else
/// what is there ("a device, FIFO or socket", "a directory", "a symbolic link to ..."):
/// writing to a temporary sibling and renaming it over /dev/full replaced the device node.
std::string OutputTargetProblem(const std::string& path);

/// Writes content to path through a temporary sibling of its own, fsync and a rename, so a
/// reader never sees half a file and a failed or interrupted write leaves the old one. Every
/// write, fsync and close is checked. Throws InputError when the target is not a regular file
/// (OutputTargetProblem), WriteError naming the file and the cause when the write fails.
/// The one way outputs are written; safe from parallel threads, even onto the same path.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// The candidate closest to `given` by edit distance (case-insensitive) when it is close
/// (at most 2 edits, or a third of the length), else "".
std::string ClosestName(const std::string& given, const std::vector<std::string>& candidates);
/// " (did you mean 'X'?)" from ClosestName, or "".
std::string DidYouMean(const std::string& given, const std::vector<std::string>& candidates);

/// The file DIR/NAME.yaml of a built-in (a world, a pilot): NAME matched exactly, else
/// case-insensitively; else InputError "WHAT 'NAME': no such built-in WHAT (did you mean
/// ...?) (built-in: a, b, c; or give a file path)".
std::string ResolveBuiltin(const std::string& dir, const std::string& name, const std::string& what);

/// Always-on check for programmer errors (not user input): prints and aborts.
#define SKYSTOP_CHECK(cond)                                                     \
  do {                                                                          \
    if (!(cond)) ::skystop::CheckFailed(#cond, __FILE__, __LINE__);             \
  } while (0)
[[noreturn]] void CheckFailed(const char* cond, const char* file, int line);

}  // namespace skystop
