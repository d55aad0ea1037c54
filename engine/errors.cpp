#include "engine/errors.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace skystop {

std::string InputMessage(const std::string& file, int line, const std::string& field,
                         const std::string& what) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  if (!field.empty()) m += ": field '" + field + "'";
  m += ": " + what;
  return m;
}

std::string ClosestName(const std::string& given, const std::vector<std::string>& candidates) {
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string a = lower(given);
  std::string best;
  size_t best_d = std::max<size_t>(3, a.size() / 3 + 1);
  for (const std::string& c : candidates) {
    const std::string b = lower(c);
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      size_t prev = row[0]++;
      for (size_t j = 1; j <= b.size(); ++j) {
        const size_t cur = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] != b[j - 1])});
        prev = cur;
      }
    }
    if (row[b.size()] < best_d) {
      best_d = row[b.size()];
      best = c;
    }
  }
  return best;
}

std::string ResolveBuiltin(const std::string& dir, const std::string& name, const std::string& what) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  for (const std::string& n : names)  // exact, then case-insensitive
    if (n == name) return dir + "/" + n + ".yaml";
  for (const std::string& n : names) {
    std::string a = n, b = name;
    for (char& c : a) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (char& c : b) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (a == b) return dir + "/" + n + ".yaml";
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError(what + " '" + name + "': no such built-in " + what + DidYouMean(name, names) +
                   " (built-in: " + list + "; or give a file path)");
}

std::string DidYouMean(const std::string& given, const std::vector<std::string>& candidates) {
  const std::string c = ClosestName(given, candidates);
  return c.empty() ? "" : " (did you mean '" + c + "'?)";
}

void CheckFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "skystop: internal check failed: %s at %s:%d\n", cond, file, line);
  std::abort();
}

}  // namespace skystop

namespace skystop {

std::string OutputTargetProblem(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";  // nothing there: a new file
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "exists and is a directory, expected a file to write";
  if (S_ISLNK(st.st_mode)) return "exists and is a symbolic link, expected a regular file to replace";
  return "exists and is a device, FIFO or socket, expected a regular file to replace";
}

std::string ReadInputFile(const std::string& path, long long max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(InputMessage(path, 0, "", "cannot open the file"));
  if (!S_ISREG(st.st_mode))
    throw InputError(InputMessage(path, 0, "", S_ISDIR(st.st_mode) ? "expected a file, got a directory"
                                                                   : "expected a regular file, got a device, FIFO or socket"));
  if (st.st_size > max_bytes)
    throw InputError(InputMessage(path, 0, "", "expected at most " + std::to_string(max_bytes >> 20) +
                                                   " MiB, the file holds " + std::to_string(st.st_size >> 20) + " MiB"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputMessage(path, 0, "", "cannot open the file"));
  std::string text;
  text.resize(static_cast<size_t>(st.st_size));
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  return text;
}

namespace {

/// "cannot write PATH (strerror(err))".
WriteError WriteFailure(const std::string& path, int err) {
  return WriteError("cannot write " + path + " (" + std::strerror(err) + ")");
}

/// Writes all of content to fd, fsyncs and closes it; 0, or the errno of the first failure
/// (fd is closed either way).
int WriteAllAndClose(int fd, const std::string& content) {
  int err = 0;
  for (size_t off = 0; off < content.size() && err == 0;) {
    const ssize_t k = ::write(fd, content.data() + off, content.size() - off);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) err = k < 0 ? errno : ENOSPC;
    else off += static_cast<size_t>(k);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  return err;
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  if (const std::string bad = OutputTargetProblem(path); !bad.empty()) throw InputError(path + ": " + bad);
  // The temporary is private to this call: trials in parallel threads may write the same
  // file (the world's obstacle tables of one cell, once per safety mode), and a name shared
  // by two writers would have one rename the other's file away from under it.
  static std::atomic<unsigned long> serial{0};
  const std::string tmp = path + ".tmp." + std::to_string(getpid()) + "." + std::to_string(serial++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteFailure(path, errno);
  int err = WriteAllAndClose(fd, content);
  if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw WriteFailure(path, err);
  }
}

size_t FirstInvalidUtf8(const std::string& text) {
  static const uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};  // the shortest form's floor
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    int n = 0;
    uint32_t cp = 0;
    if ((c >> 5) == 0x6) n = 2, cp = c & 0x1f;
    else if ((c >> 4) == 0xe) n = 3, cp = c & 0x0f;
    else if ((c >> 3) == 0x1e) n = 4, cp = c & 0x07;
    else return i;
    if (i + n > text.size()) return i;
    for (int k = 1; k < n; ++k) {
      const unsigned char cc = static_cast<unsigned char>(text[i + k]);
      if ((cc & 0xc0) != 0x80) return i;
      cp = (cp << 6) | (cc & 0x3f);
    }
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += n;
  }
  return std::string::npos;
}

int LineOf(const std::string& text, size_t offset) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + std::min(offset, text.size()), '\n'));
}

}  // namespace skystop
