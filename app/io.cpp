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
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <sys/stat.h>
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

OutputLock PrepareOutputDir(const std::string& dir, const std::string& flag) {
  return LockOutputDir(dir, flag);
}

namespace {

/// The manifest's format: 2 adds each file's size and content hash ("checks").
constexpr int kManifestFormat = 2;

std::string ManifestJson(const std::string& dir, const std::string& kind, const std::string& command,
                         bool complete, const std::string& resume_key) {
  nlohmann::ordered_json j;
  j["kind"] = kind;
  j["format"] = kManifestFormat;
  j["version"] = Version();
  j["command"] = command;
  j["complete"] = complete;
  if (!resume_key.empty()) j["resume_key"] = resume_key;
  std::vector<std::string> files;
  if (complete)
    for (const std::string& rel : ListOutputTree(dir))
      if (rel.back() != '/' && rel != "manifest.json") files.push_back(rel);
  j["files"] = files;
  if (!complete) return j.dump(2) + "\n";
  nlohmann::ordered_json checks = nlohmann::ordered_json::object();
  // The units of every CSV here (the CSVs stay plain: a header row, then data).
  nlohmann::ordered_json columns = nlohmann::ordered_json::object();
  for (const std::string& f : files) {
    const std::string bytes = ReadInputFile(dir + "/" + f);
    checks[f] = {{"bytes", bytes.size()}, {"fnv1a64", ContentHash(bytes)}};
    if (f.size() < 4 || f.compare(f.size() - 4, 4, ".csv") != 0) continue;
    columns[f] = ColumnsJson(bytes.substr(0, bytes.find('\n')));
  }
  j["checks"] = checks;
  j["columns"] = columns;
  return j.dump(2) + "\n";
}

/// A manifest --force trusts: one skystop wrote, checked field by field.
struct TrustedManifest {
  bool complete = false;
  std::map<std::string, std::pair<uint64_t, std::string>> checks;  // file -> (bytes, hash)
};

/// A relative path inside the directory: no '/', '.', '..' or empty component at either end.
bool InsidePath(const std::string& rel) {
  if (rel.empty() || rel.front() == '/' || rel.back() == '/') return false;
  for (const auto& part : std::filesystem::path(rel))
    if (part == "." || part == ".." || part.empty()) return false;
  return rel.find("//") == std::string::npos;
}

TrustedManifest ReadTrustedManifest(const std::string& path) {
  auto bad = [&](const std::string& field, const std::string& what) {
    return InputError(InputMessage(path, 0, field, what + "; this is not a manifest skystop wrote, so --force "
                                                          "leaves the directory alone"));
  };
  RequireFileOrDir(path, "an output directory");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadInputFile(path));
  } catch (const nlohmann::json::exception&) {
    throw bad("", "not JSON");
  }
  static const std::set<std::string> kKeys = {"kind", "format", "version", "command", "complete",
                                              "resume_key", "files", "checks", "columns"};
  if (!j.is_object()) throw bad("", "expected an object");
  for (const auto& [key, value] : j.items())
    if (!kKeys.count(key)) throw bad(key, "unknown key");
  if (!j.contains("kind") || !j["kind"].is_string() || !std::set<std::string>{"run", "experiment", "falsify"}.count(j["kind"]))
    throw bad("kind", "expected \"run\", \"experiment\" or \"falsify\"");
  if (!j.contains("format") || j["format"] != kManifestFormat)
    throw bad("format", "expected " + std::to_string(kManifestFormat) + " (an older skystop's manifest has no content checks)");
  if (!j.contains("command") || !j["command"].is_string()) throw bad("command", "expected a string");
  if (!j.contains("complete") || !j["complete"].is_boolean()) throw bad("complete", "expected true or false");
  if (!j.contains("files") || !j["files"].is_array()) throw bad("files", "expected a list of file names");
  TrustedManifest m;
  m.complete = j["complete"];
  const nlohmann::json checks = j.value("checks", nlohmann::json::object());
  if (!checks.is_object() || (m.complete && checks.size() != j["files"].size()))
    throw bad("checks", "expected the size and hash of every listed file");
  for (const auto& f : j["files"]) {
    if (!f.is_string() || !InsidePath(f)) throw bad("files", "expected relative names inside the directory");
    const auto c = checks.find(f.get<std::string>());
    if (!m.complete) throw bad("files", "expected none in an unfinished run");
    if (c == checks.end() || !c->is_object() || !c->contains("bytes") || !(*c)["bytes"].is_number_unsigned() ||
        !c->contains("fnv1a64") || !(*c)["fnv1a64"].is_string())
      throw bad("checks", "expected {\"bytes\", \"fnv1a64\"} for " + f.get<std::string>());
    m.checks[f] = {(*c)["bytes"].get<uint64_t>(), (*c)["fnv1a64"].get<std::string>()};
  }
  return m;
}

/// --force: removes what the manifest of dir vouches for, after checking all of it.
void EmptyRunDir(const std::string& dir, const std::string& flag, const std::vector<std::string>& entries) {
  const TrustedManifest m = ReadTrustedManifest(dir + "/manifest.json");
  std::vector<std::string> files, dirs;
  for (const std::string& rel : entries) {
    if (rel == "manifest.json") continue;
    RequireFileOrDir(dir + "/" + rel, "an output directory");  // a link or FIFO: refused, never removed
    if (rel.back() == '/') {
      dirs.push_back(rel);
      continue;
    }
    const auto c = m.checks.find(rel);
    if (m.complete && c == m.checks.end())
      throw InputError(flag + " " + dir + ": --force removes only the files its manifest lists, and " + rel +
                       " is not one of them; move it away first");
    if (m.complete) {
      const std::string bytes = ReadInputFile(dir + "/" + rel);
      if (bytes.size() != c->second.first || ContentHash(bytes) != c->second.second)
        throw InputError(flag + " " + dir + ": --force removes only what skystop wrote, and " + rel +
                         " changed since; move it away first");
    }
    files.push_back(rel);
  }
  std::error_code ec;
  for (const std::string& rel : files)
    if (!std::filesystem::remove(dir + "/" + rel, ec) || ec) throw WriteError("cannot remove " + dir + "/" + rel + " (" + ec.message() + ")");
  for (auto it = dirs.rbegin(); it != dirs.rend(); ++it)  // deepest first
    if (!std::filesystem::remove(dir + "/" + *it, ec) || ec)
      throw InputError(flag + " " + dir + ": " + *it + " is not empty after --force (" + ec.message() + ")");
  if (!std::filesystem::remove(dir + "/manifest.json", ec) || ec)
    throw WriteError("cannot remove " + dir + "/manifest.json (" + ec.message() + ")");
}

}  // namespace

OutputLock PrepareRunDir(const std::string& dir, const std::string& flag, bool force, const std::string& kind,
                         const std::string& command, const std::string& resume_key) {
  OutputLock lock = LockOutputDir(dir, flag);
  const std::vector<std::string> entries = ListOutputTree(dir);
  if (!entries.empty()) {
    std::error_code ec;
    const bool ours = std::filesystem::is_regular_file(dir + "/manifest.json", ec);
    if (!force)
      throw InputError(flag + " " + dir + ": the directory already holds " +
                       (ours ? "a run" : "files") + "; give another directory, or --force to empty it first" +
                       (ours && kind == "experiment" ? " (or --resume to finish an interrupted one)" : ""));
    if (!ours)
      throw InputError(flag + " " + dir + ": --force empties only a directory skystop wrote (with a "
                       "manifest.json); this one has none, so it is left alone");
    EmptyRunDir(dir, flag, entries);
  }
  WriteFileAtomic(dir + "/manifest.json", ManifestJson(dir, kind, command, false, resume_key));
  return lock;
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
    RequireFileOrDir(path, "an output directory");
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
                  const std::string& resume_key, OutputLock* lock) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string path = dir + "/manifest.json";
  struct stat st {};
  if (::lstat(dir.c_str(), &st) == 0) *lock = LockOutputDir(dir, flag);  // first: a writer may be starting
  if (!lock->held() || !fs::exists(path, ec))
    throw InputError(flag + " " + dir + ": --resume: no run to resume here (no manifest.json)");
  const Manifest m = ReadManifest(path, kind);
  if (m.resume_key != resume_key)
    throw InputError(path + ": field 'command': --resume needs the same command; the run here is `" +
                     m.resume_key + "`, this one is `" + resume_key + "`");
  const std::string progress = dir + "/.progress";
  if (::lstat(progress.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) RequireFileOrDir(progress, "--resume's progress");
    for (const std::string& rel : ListOutputTree(progress)) RequireFileOrDir(progress + "/" + rel, "--resume's progress");
  }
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
