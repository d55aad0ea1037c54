#include "app/output.h"

#include "engine/errors.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <utility>

namespace skystop::app {

namespace fs = std::filesystem;

OutputLock::OutputLock(OutputLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), path_(std::move(other.path_)) {}

OutputLock& OutputLock::operator=(OutputLock&& other) noexcept {
  std::swap(fd_, other.fd_);
  std::swap(path_, other.path_);
  return *this;
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  // Unlinked while still held: a writer that opened this file meanwhile finds, once it has
  // the lock, that the name no longer leads to it, and starts again (LockOutputDir).
  ::unlink(path_.c_str());
  ::close(fd_);
}

namespace {

/// This process's command line, arguments separated by spaces (/proc/self/cmdline).
std::string OwnCommandLine() {
  std::string text;
  if (FILE* f = std::fopen("/proc/self/cmdline", "rb")) {
    char buf[4096];
    size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() < 8192) text.append(buf, n);
    std::fclose(f);
  }
  std::replace(text.begin(), text.end(), '\0', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

/// What the lock file at `path` says of its holder ("pid 123: skystop ..."), one line.
std::string HolderOf(int fd) {
  std::string text(512, '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<size_t>(n) : 0);
  for (char& c : text)
    if (c == '\n') c = ' ';
    else if (static_cast<unsigned char>(c) < 0x20) c = '?';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "a process that has not yet said which" : text;
}

/// True when fd is still the file `path` names (not unlinked by a holder that let go).
bool StillNamed(int fd, const std::string& path) {
  struct stat a {}, b {};
  return ::fstat(fd, &a) == 0 && ::lstat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

/// Checks that dir exists as a real directory (creating it when missing).
void RequireOutputDir(const std::string& dir, const std::string& flag) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) == 0 && S_ISLNK(st.st_mode))
    throw InputError(flag + " " + dir + ": is a symbolic link; give the directory it points to, skystop does "
                     "not write through links");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(flag + " " + dir + ": exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(flag + " " + dir + ": cannot create the directory (" + ec.message() + ")");
  if (::access(dir.c_str(), W_OK) != 0) throw InputError(flag + " " + dir + ": the directory is not writable");
}

}  // namespace

OutputLock LockOutputDir(const std::string& dir, const std::string& flag) {
  RequireOutputDir(dir, flag);
  const std::string path = dir + "/" + kLockFileName;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
      throw InputError(flag + " " + dir + ": cannot open its lock file " + path + " (" + std::strerror(errno) + ")");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = HolderOf(fd);
      ::close(fd);
      throw InputError(flag + " " + dir + ": another skystop is writing this directory (" + holder +
                       "); wait for it to end, or give another directory");
    }
    if (!StillNamed(fd, path)) {  // its holder let go and removed it: take the new one
      ::close(fd);
      continue;
    }
    const std::string me = "pid " + std::to_string(::getpid()) + ": " + OwnCommandLine() + "\n";
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
      const std::string why = std::strerror(errno);
      ::unlink(path.c_str());
      ::close(fd);
      throw WriteError("cannot write " + path + " (" + why + ")");
    }
    return OutputLock(fd, path);
  }
  throw InputError(flag + " " + dir + ": its lock changed hands 100 times; try again");
}

StagingDir::StagingDir(const std::string& parent, const std::string& name)
    : path_(parent + "/." + name + ".tmp." + std::to_string(::getpid())), target_(parent + "/" + name) {
  std::error_code ec;
  fs::remove_all(path_, ec);  // a crashed run of this pid's number
  fs::create_directories(path_, ec);
  if (ec) throw WriteError("cannot create " + path_ + " (" + ec.message() + ")");
}

StagingDir::~StagingDir() {
  if (published_) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void StagingDir::Publish() {
  std::error_code ec;
  fs::remove_all(target_, ec);
  fs::rename(path_, target_, ec);
  if (ec) throw WriteError("cannot move " + path_ + " to " + target_ + " (" + ec.message() + ")");
  published_ = true;
}

std::vector<std::string> ListOutputTree(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    std::string rel = it->path().lexically_relative(dir).string();  // fs::relative would follow a link
    if (rel == kLockFileName) continue;
    if (rel == kWorkDirName) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory(ec) && !it->is_symlink(ec)) rel += "/";
    out.push_back(rel);
  }
  if (ec) throw InputError(dir + ": cannot list the directory (" + ec.message() + ")");
  std::sort(out.begin(), out.end());
  return out;
}

void RequireFileOrDir(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) throw InputError(path + ": cannot read " + what + " (" + std::strerror(errno) + ")");
  if (S_ISREG(st.st_mode) || S_ISDIR(st.st_mode)) return;
  throw InputError(path + ": expected a regular file or a directory in " + what + ", got " +
                   (S_ISLNK(st.st_mode) ? "a symbolic link (never followed)" : "a FIFO, device or socket"));
}

void RequireRegularFile(const std::string& path, const std::string& what) {
  const std::string parent = fs::path(path).parent_path().string();
  if (!parent.empty()) RequireFileOrDir(parent, what);
  RequireFileOrDir(path, what);
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(path, ec))) throw InputError(path + ": expected a regular file in " + what + ", got a directory");
}

void CopyRegularFile(const std::string& src, const std::string& dst) {
  RequireRegularFile(src, "a copied tree");
  const int fd = ::open(src.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (fd >= 0) ::close(fd);
    throw InputError(src + ": expected a regular file to copy");
  }
  if (st.st_size > kMaxInputBytes) {
    ::close(fd);
    throw InputError(src + ": expected at most " + std::to_string(kMaxInputBytes >> 20) + " MiB to copy");
  }
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t k = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    got += static_cast<size_t>(k);
  }
  ::close(fd);
  if (got != bytes.size()) throw InputError(src + ": the file changed size while it was copied");
  WriteFileAtomic(dst, bytes);
}

void RequireRegularTree(const std::string& src) {
  RequireFileOrDir(src, "a copied tree");
  for (const std::string& rel : ListOutputTree(src)) RequireFileOrDir(src + "/" + rel, "a copied tree");
}

void CopyTree(const std::string& src, const std::string& dst) {
  RequireRegularTree(src);  // all of it, before the first copy
  const std::vector<std::string> entries = ListOutputTree(src);
  std::error_code ec;
  fs::create_directories(dst, ec);
  if (ec) throw WriteError("cannot create " + dst + " (" + ec.message() + ")");
  for (const std::string& rel : entries) {
    if (rel.back() == '/') {
      fs::create_directories(dst + "/" + rel, ec);
      if (ec) throw WriteError("cannot create " + dst + "/" + rel + " (" + ec.message() + ")");
    } else {
      CopyRegularFile(src + "/" + rel, dst + "/" + rel);
    }
  }
}

void RefuseOutOverParts(const std::string& out, const std::vector<std::string>& parts, const std::string& flag) {
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(out, ec);
  if (ec) return;
  for (const std::string& part : parts) {
    const fs::path p = fs::weakly_canonical(part, ec);
    if (ec) continue;
    const auto [end, unused] = std::mismatch(o.begin(), o.end(), p.begin(), p.end());
    (void)unused;
    if (end == o.end())
      throw InputError(flag + " " + out + ": --force would empty it, and it " +
                       (o == p ? "is" : "holds") + " the part " + part + " being merged; give another --out");
  }
}

std::string ContentHash(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace skystop::app
