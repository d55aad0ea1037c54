// The output layer (issue 27, item 1): one lock per output directory, --force that removes
// only what a skystop manifest vouches for, no link followed, and every write checked, so
// that a full disk gives one message, exit 3 and nothing torn.
#include "cli_util.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

namespace skystop_test {
namespace {

/// The binary started in the background, stdout and stderr to files in `io`.
pid_t StartSkystop(const std::vector<std::string>& args, const std::string& io) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open((io + "/out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open((io + "/err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> argv = {const_cast<char*>(SKYSTOP_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SKYSTOP_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int WaitExit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

std::vector<std::string> ExperimentArgs(const std::string& world, const std::string& beta, int trials,
                                        const std::string& out) {
  return {"experiment", "--worlds", world, "--trials", std::to_string(trials), "--safety", "on",
          "--set", "safety.beta=" + beta, "--jobs", "1", "--quiet", "--out", out};
}

// Experiment A (beta 0.2) holds its --out; B (beta 0.45, --force) on the same directory is
// refused, exit 2, naming A's pid and command; A ends with its own results, whole. A is
// stopped (SIGSTOP) while B tries, so the overlap does not depend on the machine's speed.
TEST(OutputLock, ASecondWriterIsRefusedAndTheFirstsOutputIsIntact) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kLaneWorld);
  const std::string out = d.path() + "/e";
  fs::create_directories(d.path() + "/a");
  const pid_t a = StartSkystop(ExperimentArgs(world, "0.2", 4, out), d.path() + "/a");
  const std::string lock = out + "/.skystop.lock";
  for (int i = 0; i < 2400 && Slurp(lock).find("pid " + std::to_string(a)) == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(Slurp(lock).find("pid " + std::to_string(a)), std::string::npos) << "A never took its lock";
  kill(a, SIGSTOP);
  std::vector<std::string> b = ExperimentArgs(world, "0.45", 4, out);
  b.push_back("--force");
  ExpectBadInput(RunSkystop(b), {"--out", out, "another skystop", "pid " + std::to_string(a), "beta=0.2"});
  std::vector<std::string> resume = ExperimentArgs(world, "0.2", 4, out);
  resume.push_back("--resume");
  ExpectBadInput(RunSkystop(resume), {"another skystop", "pid " + std::to_string(a)});
  kill(a, SIGCONT);
  ASSERT_EQ(WaitExit(a), 0) << Slurp(d.path() + "/a/err");
  const nlohmann::json m = nlohmann::json::parse(Slurp(out + "/manifest.json"));
  EXPECT_TRUE(m["complete"].get<bool>());
  EXPECT_NE(m["command"].get<std::string>().find("safety.beta=0.2"), std::string::npos);
  EXPECT_EQ(ReadCsv(out + "/trials.csv").rows.size(), 4u);
  EXPECT_NE(Slurp(out + "/experiment.json").find("0.2"), std::string::npos);
  EXPECT_FALSE(fs::exists(lock)) << "the lock file goes with its holder";
  // The lock is free again: the same --force now runs.
  ASSERT_EQ(RunSkystop(b).code, 0);
  EXPECT_NE(Slurp(out + "/manifest.json").find("safety.beta=0.45"), std::string::npos);
}

// --force removes only what the manifest lists and still matches; a forged or foreign
// manifest, an added or changed file, a link: the whole directory is refused, nothing removed.
TEST(OutputForce, RemovesOnlyWhatTheManifestVouchesFor) {
  TempDir d;
  const std::string world = d.Write("hall.yaml", kHallWorld);
  const std::string out = d.path() + "/r";
  std::vector<std::string> args = {"run", "--world", world, "--pilot", "operator", "--max-time", "1", "--out", out};
  ASSERT_EQ(RunSkystop(args).code, 0);
  args.push_back("--force");
  const std::string summary = Slurp(out + "/summary.json");
  std::ofstream(out + "/notes.txt") << "mine";
  ExpectBadInput(RunSkystop(args), {"notes.txt", "not one of them"});
  EXPECT_EQ(Slurp(out + "/notes.txt"), "mine");
  fs::remove(out + "/notes.txt");
  std::ofstream(out + "/summary.json", std::ios::app) << " ";
  ExpectBadInput(RunSkystop(args), {"summary.json", "changed"});
  std::ofstream(out + "/summary.json") << summary;
  fs::create_symlink("/etc/hostname", out + "/link");
  ExpectBadInput(RunSkystop(args), {"link", "symbolic link"});
  fs::remove(out + "/link");
  EXPECT_EQ(RunSkystop(args).code, 0);
  // A manifest skystop did not write: `{}`, and one with a listed file outside the directory.
  const std::string forged = d.path() + "/forged";
  fs::create_directories(forged);
  std::ofstream(forged + "/thesis.tex") << "precious";
  for (const char* m : {"{}", R"({"kind": "run", "format": 2, "command": "x", "complete": true,
                                  "files": ["../outside"], "checks": {"../outside": {"bytes": 1, "fnv1a64": "0"}}})"}) {
    std::ofstream(forged + "/manifest.json") << m;
    args[args.size() - 2] = forged;
    ExpectBadInput(RunSkystop(args), {"manifest.json", "not a manifest skystop wrote"});
    EXPECT_EQ(Slurp(forged + "/thesis.tex"), "precious");
  }
  // A symlinked --out is refused; what it points to is untouched.
  const std::string link = d.path() + "/via-link";
  fs::create_directory_symlink(out, link);
  args[args.size() - 2] = link;
  ExpectBadInput(RunSkystop(args), {link, "symbolic link"});
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

// report --force --out P where P is, or holds, a part being merged: refused before anything
// is removed. falsify --merge and report never copy through a link.
TEST(OutputForce, ReportOverItsOwnPartIsRefusedAndLinksAreNotCopied) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kLaneWorld);
  const std::string part = d.path() + "/all/p1";
  ASSERT_EQ(RunSkystop(ExperimentArgs(world, "0.3", 1, part)).code, 0);
  const std::string trials = Slurp(part + "/trials.csv");
  ExpectBadInput(RunSkystop({"report", part, "--force", "--out", d.path() + "/all"}), {"holds the part"});
  ExpectBadInput(RunSkystop({"report", part, "--force", "--out", part}), {"is the part"});
  EXPECT_EQ(Slurp(part + "/trials.csv"), trials);
  // A FIFO among the tracks is refused by name, and nothing is left half-written.
  for (const auto& e : fs::directory_iterator(part + "/tracks")) {
    const std::string f = e.path().string();
    fs::remove(f);
    ASSERT_EQ(mkfifo(f.c_str(), 0644), 0);
    break;
  }
  const Result r = RunSkystop({"report", part, "--out", d.path() + "/rep"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d.path() + "/rep/report.md"));
}

// --- A full disk ---------------------------------------------------------------------
// A real tmpfs, mounted by the test (so it runs as root only, and is skipped otherwise):
// the writes that fail are the real ones, whoever makes them (our writer, stb's PNG encoder
// through it, OctoMap, gnuplot), where a hook in our writer would test only the writer.

class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "the full-disk tests mount a tmpfs: run them as root";
    if (mount("tmpfs", dir_.path().c_str(), "tmpfs", 0, "size=4m") != 0)
      GTEST_SKIP() << "cannot mount a tmpfs on " << dir_.path() << ": " << std::strerror(errno);
    mounted_ = true;
    world_ = Write("hall.yaml", kHallWorld);
  }
  void TearDown() override {
    if (mounted_) umount2(dir_.path().c_str(), MNT_DETACH);
  }
  std::string Write(const std::string& name, const std::string& text) { return dir_.Write(name, text); }
  /// Fills the tmpfs until only `free_bytes` are left.
  void Fill(long free_bytes) {
    const std::string filler = dir_.path() + "/filler";
    const int fd = open(filler.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::string block(4096, 'x');
    while (write(fd, block.data(), block.size()) == static_cast<ssize_t>(block.size())) {
    }
    close(fd);
    struct stat st {};
    stat(filler.c_str(), &st);
    ASSERT_EQ(truncate(filler.c_str(), std::max<long>(0, st.st_size - free_bytes)), 0);
  }
  /// Expects exit 3 and one line of ours naming a file under `where` and the cause (OctoMap
  /// says " done." on stderr after each tree it encodes: not ours).
  void ExpectDiskFull(const Result& r, const std::string& where) {
    EXPECT_EQ(r.code, 3) << r.err;
    long ours = 0;
    std::istringstream in(r.err);
    for (std::string l; std::getline(in, l);) ours += l.rfind("skystop", 0) == 0;
    EXPECT_EQ(ours, 1) << r.err;
    EXPECT_NE(r.err.find("cannot write " + where), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  }
  /// No temporary anywhere under the tmpfs.
  void ExpectNoTemporaries() {
    for (const auto& e : fs::recursive_directory_iterator(dir_.path())) {
      const std::string n = e.path().filename().string();
      EXPECT_TRUE(n.find(".tmp.") == std::string::npos && n.find(".part") == std::string::npos &&
                  n != ".skystop.lock") << "left " << e.path();
    }
  }
  TempDir dir_;
  bool mounted_ = false;
  std::string world_;
};

TEST_F(FullDisk, ShotKeepsTheEarlierPicture) {
  const std::string png = Write("hall.png", "the earlier picture");
  Fill(8 << 10);
  ExpectDiskFull(RunSkystop({"shot", "--world", world_, "--out", png}), png);
  EXPECT_EQ(Slurp(png), "the earlier picture");
  ExpectNoTemporaries();
}

TEST_F(FullDisk, ParamsWriteLeavesNoHalfFile) {
  const std::string out = dir_.path() + "/params";
  Fill(8 << 10);
  ExpectDiskFull(RunSkystop({"params", "--write", out}), out + "/");
  for (const auto& e : fs::directory_iterator(out)) {  // each file whole, or not there
    const std::string shipped = Slurp(std::string(SKYSTOP_ASSETS_DIR) + "/" + e.path().filename().string());
    const std::string pilot = Slurp(std::string(SKYSTOP_ASSETS_DIR) + "/pilots/" + e.path().filename().string());
    EXPECT_TRUE(Slurp(e.path().string()) == shipped || Slurp(e.path().string()) == pilot) << e.path();
  }
  ExpectNoTemporaries();
}

TEST_F(FullDisk, RunOutAndMapOutAndFramesFailWholeNotTorn) {
  const std::string out = dir_.path() + "/run";
  Fill(12 << 10);
  ExpectDiskFull(RunSkystop({"run", "--world", world_, "--pilot", "operator", "--out", out}), out + "/");
  const nlohmann::json m = nlohmann::json::parse(Slurp(out + "/manifest.json"));
  EXPECT_FALSE(m["complete"].get<bool>()) << "a run that could not be written is not complete";
  Fill(4 << 10);
  const std::string bt = dir_.path() + "/map.bt";
  ExpectDiskFull(RunSkystop({"run", "--world", world_, "--pilot", "operator", "--map-out", bt}), bt);
  EXPECT_FALSE(fs::exists(bt));
  Fill(64 << 10);
  const std::string frames = dir_.path() + "/frames";
  const Result r = RunSkystop({"run", "--world", world_, "--pilot", "operator", "--max-time", "1", "--quiet",
                               "--frames", frames, "--video-size", "320x240"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(frames)) << "no frames directory with some frames missing";
  ExpectNoTemporaries();
}

TEST_F(FullDisk, ExperimentSaysSoAndLeavesNoCompleteLookingDirectory) {
  const std::string out = dir_.path() + "/exp";
  Fill(48 << 10);
  const Result r = RunSkystop(ExperimentArgs(world_, "0.3", 2, out));
  ExpectDiskFull(r, out + "/");
  const nlohmann::json m = nlohmann::json::parse(Slurp(out + "/manifest.json"));
  EXPECT_FALSE(m["complete"].get<bool>());
  ExpectNoTemporaries();
}

}  // namespace
}  // namespace skystop_test
