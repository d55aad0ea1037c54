// The output layer (issue 27, item 1): one lock per output directory, --force that removes
// only what a skystop manifest vouches for, no link followed, and every write checked, so
// that a full disk gives one message, exit 3 and nothing torn.
#include "cli_util.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <map>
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

// A reader sees the old run or the new one, never a mix: --force flies its run into the
// hidden work directory while the old one stays in view and readable, and renames it into
// place only under the swap lock, which a reader (report, falsify --merge) holds shared while
// it reads. Here the test holds that shared lock itself, as a slow reader would.
TEST(OutputSwap, ANewRunReplacesTheOldOneOnlyWhenNoReaderIsReading) {
  TempDir d;
  const std::string world = d.Write("lane.yaml", kLaneWorld);
  const std::string out = d.path() + "/e";
  ASSERT_EQ(RunSkystop(ExperimentArgs(world, "0.2", 2, out)).code, 0);
  const std::string old_trials = Slurp(out + "/trials.csv"), old_meta = Slurp(out + "/experiment.json");
  const int reader = open(out.c_str(), O_RDONLY | O_DIRECTORY);  // the swap lock is a flock on DIR
  ASSERT_GE(reader, 0);
  ASSERT_EQ(flock(reader, LOCK_SH), 0);
  std::vector<std::string> b = ExperimentArgs(world, "0.45", 2, out);
  b.push_back("--force");
  fs::create_directories(d.path() + "/b");
  const pid_t pid = StartSkystop(b, d.path() + "/b");
  // B has flown and written its run (its work manifest says complete) and waits for the reader.
  const std::string staged = out + "/.skystop-work/manifest.json";
  for (int i = 0; i < 2400 && Slurp(staged).find("\"complete\": true") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(Slurp(staged).find("\"complete\": true"), std::string::npos) << Slurp(d.path() + "/b/err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(Slurp(out + "/trials.csv"), old_trials) << "the old run stays in view while a reader reads";
  EXPECT_EQ(Slurp(out + "/experiment.json"), old_meta);
  EXPECT_NE(Slurp(out + "/manifest.json").find("safety.beta=0.2"), std::string::npos);
  EXPECT_NE(Slurp(out + "/.skystop-work/experiment.json").find("0.45"), std::string::npos);
  flock(reader, LOCK_UN);
  close(reader);
  ASSERT_EQ(WaitExit(pid), 0) << Slurp(d.path() + "/b/err");
  EXPECT_NE(Slurp(out + "/manifest.json").find("safety.beta=0.45"), std::string::npos);
  EXPECT_NE(Slurp(out + "/experiment.json").find("0.45"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/.skystop-work"));
  EXPECT_EQ(ReadCsv(out + "/trials.csv").rows.size(), 2u);
}

/// Temporaries anywhere under dir: half-written files, staging and work directories, locks.
std::vector<std::string> Temporaries(const std::string& dir) {
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos || n.find(".part") != std::string::npos || n == ".skystop-work" ||
        n == ".skystop.lock")
      left.push_back(e.path().string());
  }
  return left;
}

// Signals the same for every command: SIGTERM, raised by the command on itself at a chosen
// poll of its loop (SKYSTOP_TEST_SIGNAL_AT_POLL: mid-command whatever the machine's speed),
// ends shot, bench, run --video, play and replay --video with exit 130 and one line saying
// what was kept, true: no temporary is left, and play's flight in progress is recorded as quit.
TEST(Signals, EveryCommandEndsWith130SayingWhatWasKeptAndLeavesNoTemporary) {
  TempDir d;
  const std::string world = d.Write("hall.yaml", kHallWorld);
  const std::string xdg = "XDG_DATA_HOME=" + d.path() + "/xdg";
  auto interrupted = [&](const std::vector<std::string>& args, int poll, const std::string& kept) {
    const Result r = RunSkystop(args, {"SKYSTOP_TEST_SIGNAL_AT_POLL=" + std::to_string(poll), xdg,
                                       "SDL_VIDEODRIVER=offscreen"});
    EXPECT_EQ(r.code, 130) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find("interrupted; " + kept), std::string::npos) << args[0] << ": " << r.err;
    for (const std::string& t : Temporaries(d.path())) ADD_FAILURE() << args[0] << " left " << t;
    return r;
  };
  interrupted({"shot", "--world", world, "--size", "64x48", "--out", d.path() + "/hall.png"}, 1, "nothing was written");
  EXPECT_FALSE(fs::exists(d.path() + "/hall.png"));
  interrupted({"bench", "--trials", "1", "--world", world}, 3, "the benchmark writes no file");
  interrupted({"run", "--world", world, "--pilot", "operator", "--quiet", "--video", d.path() + "/run.mp4",
               "--video-size", "160x120"}, 10, "nothing was written");
  EXPECT_FALSE(fs::exists(d.path() + "/run.mp4"));
  // play: a scripted flight, stopped in mid-flight (the countdown is 3 s of frames).
  const std::string script = d.Write("s.csv", "0.1,confirm\n3.2,forward,0.6\n60,quit\n");
  const Result p = RunSkystop({"play", "--script", script, "--size", "128x72", "--operator", "sig", "--world", world},
                              {"SKYSTOP_TEST_SIGNAL_AT_POLL=400", xdg, "SDL_VIDEODRIVER=offscreen"});
  if (p.code == 1 && p.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << p.err;
  EXPECT_EQ(p.code, 130) << p.err;
  EXPECT_NE(p.err.find("interrupted; the flights are recorded (one in progress as quit): "), std::string::npos) << p.err;
  const std::string sessions = d.path() + "/xdg/skystop/sessions/sig";
  ASSERT_TRUE(fs::is_directory(sessions)) << p.err;
  std::string session;
  for (const auto& e : fs::directory_iterator(sessions)) session = e.path().string();
  ASSERT_FALSE(session.empty());
  EXPECT_TRUE(nlohmann::json::parse(Slurp(session + "/session.json"))["aborted"].get<bool>());
  for (const std::string& t : Temporaries(d.path())) ADD_FAILURE() << "play left " << t;
  interrupted({"replay", session, "--quiet", "--video", d.path() + "/replay.mp4", "--video-size", "160x120"}, 60,
              "nothing was written (the video's temporary is removed)");
  EXPECT_FALSE(fs::exists(d.path() + "/replay.mp4"));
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

// Links planted where skystop reads back its own trees: in a falsify part's failures/ (merge
// copies that tree), in an interrupted experiment's progress (--resume reads it), and as the
// --screenshot target. Each is refused naming the link; nothing is read or written through it.
TEST(OutputLinks, PlantedLinksInPartsProgressAndScreenshotAreRefusedNotFollowed) {
  TempDir d;
  const std::string part = d.path() + "/p1";
  ASSERT_EQ(RunSkystop({"falsify", "--families", "pole", "--trials", "2", "--seed", "3", "--jobs", "1", "--quiet",
                        "--out", part}).code, 0);
  const std::string secret = d.Write("secret/key.pem", "private");
  fs::create_directory_symlink(d.path() + "/secret", part + "/failures/pole-0000-on");
  const std::string merged = d.path() + "/m";
  ExpectBadInput(RunSkystop({"falsify", "--merge", part, "--out", merged}), {"pole-0000-on", "symbolic link"});
  EXPECT_FALSE(fs::exists(merged + "/failures")) << "nothing copied";
  for (const auto& e : fs::recursive_directory_iterator(d.path()))
    if (e.path().filename() == "key.pem") {
      EXPECT_EQ(e.path().string(), secret) << "copied through the link";
    }
  // --resume: a link among the kept trials, and the progress directory itself a link.
  const std::string world = d.Write("lane.yaml", kLaneWorld);
  const std::string exp = d.path() + "/e";
  std::vector<std::string> args = {"experiment", "--worlds", world, "--trials", "3", "--safety", "on", "--jobs", "1",
                                   "--quiet", "--out", exp};
  ASSERT_EQ(RunSkystop(args, {"SKYSTOP_TEST_SIGINT_AFTER_TRIALS=1"}).code, 130);
  const std::string progress = exp + "/.skystop-work/.progress";
  ASSERT_TRUE(fs::is_directory(progress));
  fs::create_symlink("/etc/hostname", progress + "/forest-9-on.trial.csv");
  args.push_back("--resume");
  ExpectBadInput(RunSkystop(args), {"forest-9-on.trial.csv", "symbolic link"});
  fs::remove(progress + "/forest-9-on.trial.csv");
  fs::rename(progress, d.path() + "/kept");
  fs::create_directory_symlink(d.path() + "/kept", progress);
  ExpectBadInput(RunSkystop(args), {".progress", "symbolic link"});
  EXPECT_TRUE(fs::is_symlink(progress)) << "the link is left alone";
  // play --screenshot onto a link: refused, the file it points to untouched.
  const std::string victim = d.Write("victim.png", "not a picture");
  const std::string shot = d.path() + "/shot.png";
  fs::create_symlink(victim, shot);
  const std::string script = d.Write("s.csv", "0.1,confirm\n");
  const Result r = RunSkystop({"play", "--script", script, "--size", "64x48", "--no-record", "--max-frames", "3",
                               "--screenshot", shot, "--world", world},
                              {"SDL_VIDEODRIVER=offscreen", "XDG_DATA_HOME=" + d.path() + "/xdg"});
  if (r.code == 1 && r.err.find("window") != std::string::npos) GTEST_SKIP() << "no GL window: " << r.err;
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--screenshot"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("link"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(victim), "not a picture");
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

/// Every file under dir (not the lock or swap files), with its bytes.
std::map<std::string, std::string> TreeBytes(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().rfind(".skystop.", 0) != 0)
      out[e.path().lexically_relative(dir).string()] = Slurp(e.path().string());
  return out;
}

TEST_F(FullDisk, RunOutAndMapOutAndFramesFailWholeNotTorn) {
  const std::string out = dir_.path() + "/run";
  Fill(12 << 10);
  ExpectDiskFull(RunSkystop({"run", "--world", world_, "--pilot", "operator", "--out", out}), out + "/");
  EXPECT_TRUE(TreeBytes(out).empty()) << "a run that could not be written leaves no file";
  EXPECT_FALSE(fs::exists(out + "/.skystop-work")) << "nor its work";
  // A run that is there stays, whole, when --force's new run cannot be written.
  fs::remove(dir_.path() + "/filler");
  const Result first = RunSkystop({"run", "--world", world_, "--pilot", "operator", "--max-time", "5", "--out", out, "--force"});
  ASSERT_EQ(first.code, 0) << first.err;
  const std::map<std::string, std::string> before = TreeBytes(out);
  ASSERT_TRUE(before.count("summary.json") && before.count("trajectory.csv") && before.count("manifest.json"));
  Fill(12 << 10);
  ExpectDiskFull(RunSkystop({"run", "--world", world_, "--pilot", "operator", "--out", out, "--force"}), out + "/");
  EXPECT_EQ(TreeBytes(out), before) << "the earlier run is kept, byte for byte";
  EXPECT_FALSE(fs::exists(out + "/.skystop-work"));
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
  EXPECT_FALSE(fs::exists(out + "/manifest.json")) << "nothing in it looks like a run";
  EXPECT_FALSE(fs::exists(out + "/trials.csv"));
  // What was flown is kept, unfinished, for --resume; report refuses it meanwhile.
  const nlohmann::json m = nlohmann::json::parse(Slurp(out + "/.skystop-work/manifest.json"));
  EXPECT_FALSE(m["complete"].get<bool>());
  const Result rep = RunSkystop({"report", out, "--out", dir_.path() + "/rep"});
  EXPECT_EQ(rep.code, 2) << rep.err;
  EXPECT_NE(rep.err.find("did not finish"), std::string::npos) << rep.err;
  ExpectNoTemporaries();
}

// An experiment that is there stays, whole and readable, while --force flies a new one into
// the same directory and when that one cannot be written: the new run is made visible only
// when it is complete.
TEST_F(FullDisk, ForceKeepsTheEarlierExperimentUntilTheNewOneIsComplete) {
  const std::string out = dir_.path() + "/exp";
  const Result first = RunSkystop(ExperimentArgs(world_, "0.3", 2, out));
  ASSERT_EQ(first.code, 0) << first.err;
  const std::map<std::string, std::string> before = TreeBytes(out);
  ASSERT_TRUE(before.count("trials.csv") && before.count("report.md"));
  Fill(24 << 10);
  std::vector<std::string> again = ExperimentArgs(world_, "0.45", 2, out);
  again.push_back("--force");
  ExpectDiskFull(RunSkystop(again), out + "/");
  EXPECT_EQ(TreeBytes(out).size() - before.size(), TreeBytes(out + "/.skystop-work").size())
      << "besides its kept work, the directory holds what it held";
  for (const auto& [name, bytes] : before) EXPECT_EQ(TreeBytes(out)[name], bytes) << name;
  TempDir elsewhere;  // off the full disk
  const Result rep = RunSkystop({"report", out, "--out", elsewhere.path() + "/rep"});
  EXPECT_EQ(rep.code, 0) << "the earlier run is still a run: " << rep.err;
  // Space again: --force flies the new run and it replaces the old one whole.
  fs::remove(dir_.path() + "/filler");
  const Result second = RunSkystop(again);
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_NE(Slurp(out + "/experiment.json").find("safety.beta=0.45"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/.skystop-work"));
  ExpectNoTemporaries();
}

}  // namespace
}  // namespace skystop_test
