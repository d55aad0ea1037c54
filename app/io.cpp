#include "app/io.h"

#include "engine/columns.h"
#include "engine/errors.h"
#include "engine/version.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <fcntl.h>
#include <sys/file.h>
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

bool Interrupted() {
  // For tests: a real SIGTERM, raised on ourselves at the Nth poll (a deterministic signal
  // in mid-command, where a timer would race the machine's speed).
  static std::atomic<long> polls_left = [] {
    const char* n = std::getenv("SKYSTOP_TEST_SIGNAL_AT_POLL");
    return n ? std::atol(n) : 0L;
  }();
  if (polls_left.load(std::memory_order_relaxed) > 0 && polls_left.fetch_sub(1) == 1) std::raise(SIGTERM);
  return g_interrupted != 0;
}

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

/// --force: what the manifest of dir vouches for, every entry checked (InputError naming
/// `flag` otherwise): the files, then the directories, deepest last.
struct Vouched {
  std::vector<std::string> files, dirs;
};

Vouched CheckForceable(const std::string& dir, const std::string& flag, const std::vector<std::string>& entries) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(dir + "/manifest.json", ec)))
    throw InputError(flag + " " + dir + ": --force empties only a directory skystop wrote (with a "
                     "manifest.json); this one has none, so it is left alone");
  const TrustedManifest m = ReadTrustedManifest(dir + "/manifest.json");
  Vouched v;
  for (const std::string& rel : entries) {
    if (rel == "manifest.json") continue;
    RequireFileOrDir(dir + "/" + rel, "an output directory");  // a link or FIFO: refused, never removed
    if (rel.back() == '/') {
      v.dirs.push_back(rel);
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
    v.files.push_back(rel);
  }
  return v;
}

/// Removes what CheckForceable vouched for, the manifest last.
void RemoveVouched(const std::string& dir, const std::string& flag, const Vouched& v) {
  std::error_code ec;
  for (const std::string& rel : v.files)
    if (!std::filesystem::remove(dir + "/" + rel, ec) || ec) throw WriteError("cannot remove " + dir + "/" + rel + " (" + ec.message() + ")");
  for (auto it = v.dirs.rbegin(); it != v.dirs.rend(); ++it)  // deepest first
    if (!std::filesystem::remove(dir + "/" + *it, ec) || ec)
      throw InputError(flag + " " + dir + ": " + *it + " is not empty after --force (" + ec.message() + ")");
  if (!std::filesystem::remove(dir + "/manifest.json", ec) || ec)
    throw WriteError("cannot remove " + dir + "/manifest.json (" + ec.message() + ")");
}

/// The kind written in a work directory's manifest ("" when it has none or it is unreadable).
std::string WorkKind(const std::string& work) {
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadInputFile(work + "/manifest.json"));
    if (j.is_object() && j.contains("kind") && j["kind"].is_string()) return j["kind"];
  } catch (const std::exception&) {
  }
  return "";
}

/// Removes a work directory: ours by its name, but only a tree of directories and regular
/// files (a link planted in it is refused, not followed).
void RemoveWork(const std::string& work, const std::string& flag, const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(work, ec))) return;
  try {
    RequireRegularTree(work);
  } catch (const InputError& e) {
    throw InputError(flag + " " + dir + ": " + e.what() + "; its work directory is left alone");
  }
  std::filesystem::remove_all(work, ec);
  if (ec) throw WriteError("cannot remove " + work + " (" + ec.message() + ")");
}

/// An exclusive or shared flock on the directory DIR itself (the swap lock: no file is made
/// for it, so a reader leaves nothing in the parts it reads); -1 when it cannot be opened.
int LockSwap(const std::string& dir, int how) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return -1;
  while (::flock(fd, how) != 0)
    if (errno != EINTR) {
      ::close(fd);
      return -1;
    }
  return fd;
}

}  // namespace

RunDir::RunDir(RunDir&& other) noexcept { *this = std::move(other); }

RunDir& RunDir::operator=(RunDir&& other) noexcept {
  std::swap(lock_, other.lock_);
  std::swap(dir_, other.dir_);
  std::swap(work_, other.work_);
  std::swap(flag_, other.flag_);
  std::swap(kind_, other.kind_);
  std::swap(command_, other.command_);
  std::swap(resume_key_, other.resume_key_);
  std::swap(force_, other.force_);
  std::swap(resumable_, other.resumable_);
  std::swap(in_place_, other.in_place_);
  std::swap(committed_, other.committed_);
  return *this;
}

RunDir::~RunDir() {
  if (!lock_.held() || committed_ || in_place_ || resumable_) return;
  std::error_code ec;
  std::filesystem::remove_all(work_, ec);  // checked regular when it was made, and ours since
}

std::string RunDir::KeptNote() const {
  if (in_place_) return dir_ + " keeps its files; the report was not rewritten";
  if (resumable_)
    return dir_ + " shows what it held before; the trials flown so far are kept in " + work_ +
           " (finish with the same command and --resume, or start again with --force)";
  return dir_ + " is as it was before (the unfinished work was removed)";
}

void RunDir::Commit() {
  if (in_place_) {
    WriteFileAtomic(dir_ + "/manifest.json", ManifestJson(dir_, kind_, command_, true, resume_key_));
    committed_ = true;
    return;
  }
  WriteFileAtomic(work_ + "/manifest.json", ManifestJson(work_, kind_, command_, true, resume_key_));
  const int swap = LockSwap(dir_, LOCK_EX);
  struct Unlock {
    int fd;
    ~Unlock() {
      if (fd >= 0) ::close(fd);
    }
  } unlock{swap};
  const std::vector<std::string> old = ListOutputTree(dir_);
  if (!old.empty()) RemoveVouched(dir_, flag_, CheckForceable(dir_, flag_, old));  // checked again: it is ours
  std::error_code ec;
  auto move_in = [&](const std::string& name) {
    std::filesystem::rename(work_ + "/" + name, dir_ + "/" + name, ec);
    if (ec) throw WriteError("cannot move " + work_ + "/" + name + " into " + dir_ + " (" + ec.message() + ")");
  };
  move_in("manifest.json");
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(work_)) names.push_back(e.path().filename().string());
  for (const std::string& name : names) move_in(name);
  std::filesystem::remove(work_, ec);
  committed_ = true;
}

RunDir PrepareRunDir(const std::string& dir, const std::string& flag, bool force, const std::string& kind,
                     const std::string& command, const std::string& resume_key, bool resumable) {
  RunDir r;
  r.lock_ = LockOutputDir(dir, flag);
  r.dir_ = dir;
  r.work_ = dir + "/" + kWorkDirName;
  r.flag_ = flag;
  r.kind_ = kind;
  r.command_ = command;
  r.resume_key_ = resume_key;
  r.force_ = force;
  r.resumable_ = resumable;
  const std::vector<std::string> entries = ListOutputTree(dir);
  std::error_code ec;
  if (!entries.empty()) {
    const bool ours = std::filesystem::is_regular_file(dir + "/manifest.json", ec);
    if (!force)
      throw InputError(flag + " " + dir + ": the directory already holds " +
                       (ours ? "a run" : "files") + "; give another directory, or --force to empty it first" +
                       (ours && kind == "experiment" ? " (or --resume to finish an interrupted one)" : ""));
    CheckForceable(dir, flag, entries);  // all of it now; removed at Commit
  }
  if (std::filesystem::exists(std::filesystem::symlink_status(r.work_, ec))) {
    // An unfinished run: an experiment's is kept for --resume; any other is a crashed run's.
    if (!force && WorkKind(r.work_) == "experiment")
      throw InputError(flag + " " + dir + ": the directory holds an unfinished experiment (in " + r.work_ +
                       "); finish it with the same command and --resume, or --force to start again");
    RemoveWork(r.work_, flag, dir);
  }
  std::filesystem::create_directory(r.work_, ec);
  if (ec) throw WriteError("cannot create " + r.work_ + " (" + ec.message() + ")");
  WriteFileAtomic(r.work_ + "/manifest.json", ManifestJson(r.work_, kind, command, false, resume_key));
  return r;
}

RunDir InPlaceRunDir(const std::string& dir, const std::string& flag, const std::string& kind,
                     const std::string& command) {
  RunDir r;
  r.lock_ = LockOutputDir(dir, flag);
  r.dir_ = r.work_ = dir;
  r.flag_ = flag;
  r.kind_ = kind;
  r.command_ = command;
  r.in_place_ = true;
  return r;
}

ReadLock::ReadLock(const std::string& dir) : fd_(LockSwap(dir, LOCK_SH)) {}

ReadLock::~ReadLock() {
  if (fd_ >= 0) ::close(fd_);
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
                  const std::string& resume_key, RunDir* run) {
  namespace fs = std::filesystem;
  std::error_code ec;
  struct stat st {};
  RunDir& r = *run;
  if (::lstat(dir.c_str(), &st) == 0) r.lock_ = LockOutputDir(dir, flag);  // first: a writer may be starting
  r.dir_ = dir;
  r.work_ = dir + "/" + kWorkDirName;
  r.flag_ = flag;
  r.kind_ = kind;
  r.resume_key_ = resume_key;
  r.resumable_ = true;
  const std::string work_manifest = r.work_ + "/manifest.json", manifest = dir + "/manifest.json";
  if (r.lock_.held() && !fs::exists(fs::symlink_status(r.work_, ec)) && fs::exists(manifest, ec)) {
    const Manifest m = ReadManifest(manifest, kind);
    if (m.complete && m.resume_key == resume_key) return true;
    if (!m.complete)
      throw InputError(manifest + ": field 'complete': this unfinished run was written by an older skystop, "
                       "which kept no work directory; start it again with --force");
  }
  if (!r.lock_.held() || !fs::exists(work_manifest, ec))
    throw InputError(flag + " " + dir + ": --resume: no unfinished run to resume here (no " + work_manifest + ")");
  RequireFileOrDir(r.work_, "--resume's work directory");
  const Manifest m = ReadManifest(work_manifest, kind);
  if (m.resume_key != resume_key)
    throw InputError(work_manifest + ": field 'command': --resume needs the same command; the run here is `" +
                     m.resume_key + "`, this one is `" + resume_key + "`");
  r.command_ = resume_key;
  if (const nlohmann::json j = nlohmann::json::parse(ReadInputFile(work_manifest), nullptr, false);
      j.is_object() && j.contains("command") && j["command"].is_string())
    r.command_ = j["command"];
  RequireRegularTree(r.work_);  // .progress/ and tracks/: regular files only, no link
  return false;
}

void CheckRunDirComplete(const std::string& dir, const std::string& kind) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string path = dir + "/manifest.json";
  if (!fs::exists(path, ec)) {
    if (fs::exists(fs::symlink_status(dir + "/" + kWorkDirName, ec)))
      throw InputError(dir + ": the run writing this directory did not finish (interrupted?), and no earlier run "
                       "is there; finish it with --resume or fly it again with --force");
    return;
  }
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
