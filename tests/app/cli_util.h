#pragma once
// Helpers for tests that run the real `skystop` binary: a private temp dir, a runner that
// captures exit code, stdout and stderr, and the bad-input expectation of interfaces.md.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace skystop_test {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/skystop_app_XXXXXX";
    if (!mkdtemp(tmpl.data())) ADD_FAILURE() << "mkdtemp failed";
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string Write(const std::string& name, const std::string& content) const {
    const std::string f = path_ + "/" + name;
    std::ofstream(f, std::ios::binary) << content;
    return f;
  }

 private:
  std::string path_;
};

inline std::string Slurp(const std::string& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// A small arena (short trials) with one pillar in the way of a pushing timeline (the
/// experiment and figure suites' arena).
inline const char* kLaneWorld =
    "name: lane\n"
    "bounds: {min: [-6, -4, 0], max: [6, 4, 4]}\n"
    "start: {position: [-4, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [4.5, 0, 1.5], radius: 0.8}\n"
    "max_time: 8\n"
    "obstacles:\n"
    "  - {type: cylinder, base: [0.5, 0, 0], radius: 0.3, height: 4}\n"
    "generators:\n"
    "  - {type: forest, seed: 3, region: {min: [-2, -3], max: [3, 3]}, count: 4, radius: [0.15, 0.25],\n"
    "     height: 4, min_gap: 1.0, keep_clear: {points: [[-4, 0], [4.5, 0]], radius: 1.5}}\n";

/// A small world of every obstacle kind (the CLI suites' arena).
inline const char* kHallWorld =
    "name: hall\n"
    "bounds: {min: [-10, -10, 0], max: [10, 10, 5]}\n"
    "start: {position: [-6, 0, 1.5], yaw_deg: 0}\n"
    "goal: {position: [8, 6, 1.5], radius: 1.0}\n"
    "max_time: 4\n"
    "obstacles:\n"
    "  - {type: cylinder, base: [-2, 0, 0], radius: 0.3, height: 5, name: pillar}\n"
    "  - {type: box, center: [4, -5, 1], size: [1, 2, 2], yaw_deg: 30}\n"
    "  - {type: sphere, center: [2, 5, 2], radius: 0.5}\n";

struct Result {
  int code = -1;
  std::string out, err;
};

// Runs the binary with `args` (and optional environment assignments), capturing stdout and
// stderr into files of a private temp dir.
inline Result RunSkystop(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
  TempDir io;
  std::string cmd;
  for (const auto& e : env) cmd += e.substr(0, e.find('=') + 1) + Quote(e.substr(e.find('=') + 1)) + " ";
  cmd += Quote(SKYSTOP_BINARY);
  for (const auto& a : args) cmd += " " + Quote(a);
  cmd += " >" + Quote(io.path() + "/out") + " 2>" + Quote(io.path() + "/err") + " </dev/null";
  const int st = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  r.out = Slurp(io.path() + "/out");
  r.err = Slurp(io.path() + "/err");
  return r;
}

/// A CSV written by the binary, read plainly (the tests' files hold no quoted fields).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& n) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return static_cast<int>(i);
    return -1;
  }
};

inline Csv ReadCsv(const std::string& path) {
  Csv c;
  std::istringstream in(Slurp(path));
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::string cur;
    for (char ch : l) {
      if (ch == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    f.push_back(cur);
    return f;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) c.rows.push_back(split(line));
  return c;
}

inline long Lines(const std::string& s) {
  long n = 0;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) ++n;
  return n;
}

// Exit 2, stdout empty, exactly one non-empty stderr line holding every `needle`.
inline void ExpectBadInput(const Result& r, const std::vector<std::string>& needles) {
  EXPECT_EQ(r.code, 2) << "stderr: " << r.err;
  EXPECT_EQ(Lines(r.err), 1) << "expected one line on stderr, got:\n" << r.err;
  for (const auto& n : needles)
    EXPECT_NE(r.err.find(n), std::string::npos) << "stderr does not mention '" << n << "':\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
}

}  // namespace skystop_test
