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
/// The output directory of one run (interfaces.md section 6), locked for the writer's life.
/// The new run is written into work() (DIR/.skystop-work/, with its own manifest saying
/// "complete": false), so DIR shows what it held before until Commit(): the previous run's
/// files are removed (those its manifest vouches for, checked again), the new ones renamed
/// into place and the complete manifest renamed in last, under the swap lock readers take
/// (ReadLock: a flock on DIR itself), so a reader sees the old run or the new one. A RunDir destroyed before Commit
/// (a signal, a full disk, an error) removes its work directory, or keeps it for --resume when
/// made with `resumable`. An in-place RunDir (a part's report written where it is) writes
/// straight into DIR and Commit only rewrites the manifest.
class RunDir {
 public:
  RunDir() = default;
  RunDir(RunDir&& other) noexcept;
  RunDir& operator=(RunDir&& other) noexcept;
  RunDir(const RunDir&) = delete;
  RunDir& operator=(const RunDir&) = delete;
  ~RunDir();
  /// The directory the command writes into.
  const std::string& work() const { return work_; }
  /// Makes the work visible in DIR (see above) and marks it complete.
  void Commit();
  /// For a message when the run ends before Commit: what DIR holds now.
  std::string KeptNote() const;

 private:
  friend RunDir PrepareRunDir(const std::string&, const std::string&, bool, const std::string&,
                              const std::string&, const std::string&, bool);
  friend RunDir InPlaceRunDir(const std::string&, const std::string&, const std::string&, const std::string&);
  friend bool ResumeRunDir(const std::string&, const std::string&, const std::string&, const std::string&,
                           RunDir*);
  OutputLock lock_;
  std::string dir_, work_, flag_, kind_, command_, resume_key_;
  bool force_ = false, resumable_ = false, in_place_ = false, committed_ = false;
};

/// Creates and locks DIR (LockOutputDir) and starts a run of `kind` in its work directory. A
/// DIR that already holds files is refused unless `force`; with it, its manifest must be one
/// skystop wrote and every file it holds one that manifest lists with the size and content
/// hash recorded at completion (an unfinished run's manifest lists none: its regular files
/// go), checked now and removed only at Commit; a manifest skystop did not write, a file it
/// does not list or that changed, a link, a FIFO or a device refuses the whole directory.
/// An unfinished resumable run's work directory is refused without `force` (--resume
/// finishes it). Throws InputError naming `flag`. `resume_key` is kept for ResumeRunDir.
[[nodiscard]] RunDir PrepareRunDir(const std::string& dir, const std::string& flag, bool force,
                                   const std::string& kind, const std::string& command,
                                   const std::string& resume_key = "", bool resumable = false);
/// DIR, locked, written in place (report --out naming one of its parts).
[[nodiscard]] RunDir InPlaceRunDir(const std::string& dir, const std::string& flag, const std::string& kind,
                                   const std::string& command);
/// For --resume: DIR must hold an unfinished run of `kind` with the same resume key in its
/// work directory, whose .progress/ (when there) is a directory of regular files, no link
/// (else InputError naming `flag`). Locks DIR into *run. True when the run in DIR is in fact
/// complete (nothing to do).
bool ResumeRunDir(const std::string& dir, const std::string& flag, const std::string& kind,
                  const std::string& resume_key, RunDir* run);

/// A shared flock on the directory DIR itself while a reader reads it: RunDir::Commit takes it
/// exclusively for its renames, so the files read belong to one run. Nothing is written.
class ReadLock {
 public:
  explicit ReadLock(const std::string& dir);
  ~ReadLock();
  ReadLock(const ReadLock&) = delete;
  ReadLock& operator=(const ReadLock&) = delete;

 private:
  int fd_ = -1;
};

/// When DIR/manifest.json exists: throws InputError unless it is of `kind` and complete (an
/// interrupted run's files are not a run). A directory without one passes (older runs),
/// unless it holds only an unfinished run's work directory.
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
