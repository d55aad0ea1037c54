#include "app/io.h"

#include "engine/errors.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

namespace skystop::app {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void OnInterrupt(int) { g_interrupted = 1; }
}  // namespace

void InstallInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool Interrupted() { return g_interrupted != 0; }

void ThrowIfInterrupted(const std::string& kept) {
  if (Interrupted()) throw Interruption(kept);
}

void PrepareOutputDir(const std::string& dir, const std::string& flag) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(flag + " " + dir + ": exists and is not a directory");
  fs::create_directories(dir, ec);
  if (ec) throw InputError(flag + " " + dir + ": cannot create the directory (" + ec.message() + ")");
  if (access(dir.c_str(), W_OK) != 0)
    throw InputError(flag + " " + dir + ": the directory is not writable");
}

void WriteFileAtomic(const std::string& path, const std::string& content) {
  if (const std::string bad = OutputTargetProblem(path); !bad.empty()) throw InputError(path + ": " + bad);
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + path);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path);
  }
}

std::string ReadFile(const std::string& path) { return ReadInputFile(path); }

std::string ReadFileOr(const std::string& path, const std::string& hint) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": cannot open the file (" + hint + ")");
  return ReadInputFile(path);
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

long WallMicros() {
  return static_cast<long>(std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::steady_clock::now().time_since_epoch())
                               .count());
}

}  // namespace skystop::app
