#include "app/io.h"

#include "engine/columns.h"
#include "engine/errors.h"
#include "engine/version.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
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

namespace {

std::string ManifestJson(const std::string& dir, const std::string& kind, const std::string& command,
                         bool complete, const std::string& resume_key) {
  namespace fs = std::filesystem;
  nlohmann::ordered_json j;
  j["kind"] = kind;
  j["version"] = Version();
  j["command"] = command;
  j["complete"] = complete;
  if (!resume_key.empty()) j["resume_key"] = resume_key;
  std::vector<std::string> files;
  if (complete) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (!it->is_regular_file()) continue;
      const std::string rel = fs::relative(it->path(), dir).string();
      if (rel != "manifest.json") files.push_back(rel);
    }
    std::sort(files.begin(), files.end());
  }
  j["files"] = files;
  // The units of every CSV here (the CSVs stay plain: a header row, then data).
  nlohmann::ordered_json columns = nlohmann::ordered_json::object();
  for (const std::string& f : files) {
    if (f.size() < 4 || f.compare(f.size() - 4, 4, ".csv") != 0) continue;
    std::ifstream in(dir + "/" + f, std::ios::binary);
    std::string header;
    std::getline(in, header);
    columns[f] = ColumnsJson(header);
  }
  if (complete) j["columns"] = columns;
  return j.dump(2) + "\n";
}

}  // namespace

void PrepareRunDir(const std::string& dir, const std::string& flag, bool force, const std::string& kind,
                   const std::string& command, const std::string& resume_key) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(dir, ec) && !fs::is_empty(dir, ec)) {
    const bool ours = fs::is_regular_file(dir + "/manifest.json", ec);
    if (!force)
      throw InputError(flag + " " + dir + ": the directory already holds " +
                       (ours ? "a run" : "files") + "; give another directory, or --force to empty it first" +
                       (ours && kind == "experiment" ? " (or --resume to finish an interrupted one)" : ""));
    if (!ours)
      throw InputError(flag + " " + dir + ": --force empties only a directory skystop wrote (with a "
                       "manifest.json); this one has none, so it is left alone");
    for (const auto& e : fs::directory_iterator(dir, ec)) fs::remove_all(e.path(), ec);
    if (ec) throw InputError(flag + " " + dir + ": cannot empty it (" + ec.message() + ")");
  }
  PrepareOutputDir(dir, flag);
  WriteFileAtomic(dir + "/manifest.json", ManifestJson(dir, kind, command, false, resume_key));
}

void CompleteRunDir(const std::string& dir, const std::string& kind, const std::string& command,
                    const std::string& resume_key) {
  WriteFileAtomic(dir + "/manifest.json", ManifestJson(dir, kind, command, true, resume_key));
}

namespace {

/// DIR/manifest.json, checked: an object of `kind` with a string resume_key and a bool
/// complete (a wrong type is bad input, not an internal error).
struct Manifest {
  std::string resume_key;
  bool complete = false;
};

Manifest ReadManifest(const std::string& path, const std::string& kind) {
  Manifest m;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadInputFile(path));
    if (!j.is_object() || !j.contains("kind") || !j["kind"].is_string() || j["kind"] != kind)
      throw InputError(path + ": field 'kind': expected \"" + kind + "\"");
    m.resume_key = j.value("resume_key", std::string());
    m.complete = j.value("complete", false);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not a valid manifest (" + std::string(e.what()) + ")");
  }
  return m;
}

}  // namespace

bool ResumeRunDir(const std::string& dir, const std::string& flag, const std::string& kind,
                  const std::string& resume_key) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string path = dir + "/manifest.json";
  if (!fs::exists(path, ec))
    throw InputError(flag + " " + dir + ": --resume: no run to resume here (no manifest.json)");
  const Manifest m = ReadManifest(path, kind);
  if (m.resume_key != resume_key)
    throw InputError(path + ": field 'command': --resume needs the same command; the run here is `" +
                     m.resume_key + "`, this one is `" + resume_key + "`");
  if (access(dir.c_str(), W_OK) != 0) throw InputError(flag + " " + dir + ": the directory is not writable");
  return m.complete;
}

void CheckRunDirComplete(const std::string& dir, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string path = dir + "/manifest.json";
  if (!fs::exists(path, ec)) return;
  if (!ReadManifest(path, kind).complete)
    throw InputError(path + ": field 'complete': the run that wrote " + dir +
                     " did not finish (interrupted?); its files are not a run. Fly it again with --force");
}

void RequireExtension(const std::string& path, const std::string& flag, const std::string& ext,
                      const std::string& what) {
  std::string tail = path.size() >= ext.size() ? path.substr(path.size() - ext.size()) : "";
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (tail == ext) return;
  const size_t dot = path.rfind('.');
  const std::string given = dot == std::string::npos || path.find('/', dot) != std::string::npos ? "no extension" : "'" + path.substr(dot) + "'";
  throw InputError(flag + " " + path + ": expected a file name ending in " + ext + " (skystop writes " + what +
                   "), got " + given);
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
