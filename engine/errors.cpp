#include "engine/errors.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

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

}  // namespace skystop
