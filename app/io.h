#pragma once
// Output helpers for the commands: directories that are checked before any work starts,
// and files that appear whole or not at all.

#include "app/output.h"

#include <stdexcept>
#include <string>

namespace skystop::app {

/// Creates dir (and parents), checks it is writable and locks it (LockOutputDir); throws
/// InputError naming `flag`. Keep the lock until the last file is written.
[[nodiscard]] OutputLock PrepareOutputDir(const std::string& dir, const std::string& flag);
/// The output directory of one run (interfaces.md section 6), created when missing and
/// locked. One that already holds files is refused unless `force`, which first removes the
/// files its manifest lists, each only if it still has the size and content hash recorded at
/// completion (an unfinished run's manifest lists none: its regular files go); a manifest
/// skystop did not write, a file it does not list or that changed, a link, a FIFO or a device
/// refuses the whole directory before anything is removed. Then writes DIR/manifest.json:
/// {"kind", "format", "command", "complete": false}. Throws InputError naming `flag`.
/// `resume_key` (optional) is kept in the manifest for ResumeRunDir.
[[nodiscard]] OutputLock PrepareRunDir(const std::string& dir, const std::string& flag, bool force,
                                       const std::string& kind, const std::string& command,
                                       const std::string& resume_key = "");
/// Rewrites DIR/manifest.json with "complete": true and the files the directory now holds,
/// each with its size and content hash.
void CompleteRunDir(const std::string& dir, const std::string& kind, const std::string& command,
                    const std::string& resume_key = "");
/// For --resume: DIR must hold an unfinished run of `kind` with the same resume key, and its
/// .progress/ (when there) must be a directory of regular files, no link (else InputError
/// naming `flag`). Locks DIR into *lock. True when that run is in fact complete (nothing to do).
bool ResumeRunDir(const std::string& dir, const std::string& flag, const std::string& kind,
                  const std::string& resume_key, OutputLock* lock);
/// When DIR/manifest.json exists: throws InputError unless it is of `kind` and complete (an
/// interrupted run's files are not a run). A directory without one (older runs) passes.
void CheckRunDirComplete(const std::string& dir, const std::string& kind);

/// Output formats follow the file name: throws InputError naming `flag` unless `path` ends
/// in `ext` (case-insensitive, e.g. ".mp4"); `what` names the format ("an MP4 video").
void RequireExtension(const std::string& path, const std::string& flag, const std::string& ext,
                      const std::string& what);

/// The whole file as text; throws InputError naming it when it cannot be read.
std::string ReadFile(const std::string& path);
/// s quoted for a POSIX shell ('...').
std::string ShellQuote(const std::string& s);
/// Reads an input file (ReadInputFile); a missing one throws InputError "PATH: cannot open
/// the file (HINT)", e.g. "is this an experiment directory?".
std::string ReadFileOr(const std::string& path, const std::string& hint);

/// SIGINT and SIGTERM set a flag (and nothing else); long loops poll Interrupted() and throw
/// Interruption, which main() turns into one message and exit 130 after every destructor
/// has removed its temporaries (a video's .part file, a session's hidden directory).
void InstallInterruptHandlers();
bool Interrupted();
/// Thrown by a loop that saw Interrupted(); what() says what was kept.
class Interruption : public std::runtime_error {
 public:
  explicit Interruption(const std::string& kept) : std::runtime_error(kept) {}
};
/// Throws Interruption(kept) when a signal has arrived.
void ThrowIfInterrupted(const std::string& kept = "nothing was written");

/// Wall-clock microseconds (steady clock): the app layer owns the clock.
long WallMicros();

}  // namespace skystop::app
