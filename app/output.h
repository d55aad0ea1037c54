#pragma once
// The output layer: every output directory is locked for the command's life, never reached
// through a symbolic link, and filled only with regular files written whole (WriteFileAtomic)
// or copied from regular files. io.h builds the run directories (manifests, --force,
// --resume) on top of it.

#include <cstdint>
#include <string>
#include <vector>

namespace skystop::app {

/// The lock file inside a locked output directory: never listed in a manifest, never copied,
/// removed when the lock is released.
inline constexpr const char* kLockFileName = ".skystop.lock";
/// The hidden work directory inside a run directory: a run's files are written there and made
/// visible by RunDir::Commit (io.h). Never listed in a manifest, never copied.
inline constexpr const char* kWorkDirName = ".skystop-work";

/// An exclusive flock on DIR/.skystop.lock, held until destroyed (the lock file records the
/// holder's pid and command line for the writer it refuses).
class OutputLock {
 public:
  OutputLock() = default;
  OutputLock(OutputLock&& other) noexcept;
  OutputLock& operator=(OutputLock&& other) noexcept;
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  ~OutputLock();
  /// True while the lock is held.
  bool held() const { return fd_ >= 0; }

 private:
  friend OutputLock LockOutputDir(const std::string& dir, const std::string& flag);
  OutputLock(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

/// A directory staged inside an output directory, PARENT/.NAME.tmp.PID: filled, then moved
/// into place as PARENT/NAME by Publish (a rename); removed by the destructor otherwise
/// (an interruption, a full disk).
class StagingDir {
 public:
  StagingDir(const std::string& parent, const std::string& name);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  /// The staged directory to write into.
  const std::string& path() const { return path_; }
  /// Replaces PARENT/NAME (what was there is removed) by the staged tree.
  void Publish();

 private:
  std::string path_, target_;
  bool published_ = false;
};

/// Creates DIR (and parents) when missing and takes its lock. Throws InputError naming `flag`
/// when DIR is a symbolic link or not a directory, cannot be created or written, or another
/// process holds the lock ("... pid 123: skystop experiment ...").
[[nodiscard]] OutputLock LockOutputDir(const std::string& dir, const std::string& flag);

/// The entries of DIR, recursively, relative to it, without following any link, the lock file
/// and the work directory left out; directories end in '/'.
std::vector<std::string> ListOutputTree(const std::string& dir);

/// Throws InputError naming `path` unless it is a regular file or a directory (lstat: a
/// symbolic link, a FIFO, a device or a socket is refused, never followed or read).
void RequireFileOrDir(const std::string& path, const std::string& what);

/// Throws InputError naming `path` unless it is a regular file, reached through no link
/// (neither it nor its directory is one).
void RequireRegularFile(const std::string& path, const std::string& what);
/// Copies the regular file src to dst, whole or not at all; src must be a regular file, not
/// reached through a link (InputError naming it otherwise).
void CopyRegularFile(const std::string& src, const std::string& dst);
/// Throws InputError naming the first link, FIFO, device or socket in the tree src (src too).
void RequireRegularTree(const std::string& src);
/// Copies the tree src into dst (created): directories and regular files only; a link, FIFO,
/// device or socket anywhere in it is refused (RequireRegularTree) before anything is copied.
void CopyTree(const std::string& src, const std::string& dst);

/// --force on `out` merging `parts`: throws InputError naming `flag` when out is one of the
/// parts or holds one (emptying it would delete what is being merged).
void RefuseOutOverParts(const std::string& out, const std::vector<std::string>& parts, const std::string& flag);

/// FNV-1a (64 bit) of a file's bytes, as 16 hex digits: the content check of a manifest.
std::string ContentHash(const std::string& bytes);

}  // namespace skystop::app
