#include "engine/render/video.h"

#include "engine/errors.h"
#include "engine/render/image_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

extern char** environ;

namespace skystop::render {
namespace {

std::atomic<int> g_serial{0};

bool IsDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool Exists(const std::string& p) {
  struct stat st;
  return ::lstat(p.c_str(), &st) == 0;
}

bool DirEmpty(const std::string& p) {
  DIR* d = ::opendir(p.c_str());
  if (!d) return false;
  bool empty = true;
  while (dirent* e = ::readdir(d)) {
    if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) {
      empty = false;
      break;
    }
  }
  ::closedir(d);
  return empty;
}

void RemoveTree(const std::string& p) {
  if (DIR* d = ::opendir(p.c_str())) {
    while (dirent* e = ::readdir(d)) {
      if (!std::strcmp(e->d_name, ".") || !std::strcmp(e->d_name, "..")) continue;
      ::unlink((p + "/" + e->d_name).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(p.c_str());
}

/// The executable `prog` resolves to (searching PATH when it has no '/'), or "".
std::string FindProgram(const std::string& prog) {
  if (prog.find('/') != std::string::npos) return ::access(prog.c_str(), X_OK) == 0 ? prog : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string c = dir + "/" + prog;
    if (::access(c.c_str(), X_OK) == 0 && !IsDir(c)) return c;
  }
  return "";
}

void SplitPath(const std::string& path, std::string* dir, std::string* base) {
  std::string p = path;
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const size_t s = p.rfind('/');
  if (s == std::string::npos) {
    *dir = ".";
    *base = p;
  } else {
    *dir = s == 0 ? "/" : p.substr(0, s);
    *base = p.substr(s + 1);
  }
}

std::string Tail(const std::string& file, size_t max_chars = 600) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s.size() > max_chars ? "..." + s.substr(s.size() - max_chars) : s;
}

}  // namespace

void ParseVideoSize(const std::string& s, int* width, int* height, const std::string& field) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  const int n = std::sscanf(s.c_str(), "%d%c%d%c", &w, &x, &h, &extra);
  auto bad = [&](const std::string& why) {
    return InputError(field + ": expected WxH with even W and H in 16..7680, got '" + s + "'" + why);
  };
  if (n != 3 || (x != 'x' && x != 'X')) throw bad("");
  if (w < 16 || h < 16 || w > 7680 || h > 7680) throw bad(" (out of range)");
  if (w % 2 || h % 2) throw bad(" (odd)");
  *width = w;
  *height = h;
}

struct VideoWriter::Impl {
  VideoOptions opt;
  std::string target, temp, log;
  pid_t child = -1;
  int pipe_fd = -1;
  std::thread worker;
  std::mutex mu;
  std::condition_variable cv_space, cv_work;
  std::deque<std::vector<uint8_t>> queue;
  std::vector<std::vector<uint8_t>> pool;
  bool closing = false, aborting = false, done = false;
  std::atomic<bool> failed{false};
  std::string error;
  std::atomic<int64_t> written{0};
  int64_t queued = 0;
  std::function<void(int64_t)> progress;
  size_t frame_bytes = 0;

  void Run() {
    // A dead ffmpeg must give EPIPE here, not kill the process.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    for (;;) {
      std::vector<uint8_t> frame;
      {
        std::unique_lock<std::mutex> lk(mu);
        cv_work.wait(lk, [&] { return !queue.empty() || closing || aborting; });
        if (aborting || (queue.empty() && closing)) return;
        frame = std::move(queue.front());
        queue.pop_front();
      }
      cv_space.notify_all();
      if (!failed) {
        if (opt.frames_dir) {
          char name[32];
          std::snprintf(name, sizeof name, "/frame_%06lld.png", static_cast<long long>(written.load()));
          try {
            WritePng(temp + name, opt.width, opt.height, frame.data());
          } catch (const std::exception& e) {
            Fail(e.what());
          }
        } else {
          size_t off = 0;
          while (off < frame.size()) {
            const ssize_t k = ::write(pipe_fd, frame.data() + off, frame.size() - off);
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) {
              Fail(std::string("ffmpeg stopped reading frames (") + std::strerror(errno) + ")");
              break;
            }
            off += static_cast<size_t>(k);
          }
        }
        if (!failed) ++written;
      }
      std::lock_guard<std::mutex> lk(mu);
      pool.push_back(std::move(frame));
    }
  }

  void Fail(const std::string& why) {
    std::lock_guard<std::mutex> lk(mu);
    if (!failed) error = why;
    failed = true;
    cv_space.notify_all();
  }

  void StopWorker(bool abort) {
    {
      std::lock_guard<std::mutex> lk(mu);
      if (abort) aborting = true;
      closing = true;
    }
    cv_work.notify_all();
    cv_space.notify_all();
    if (worker.joinable()) worker.join();
  }

  // Closes the pipe and reaps ffmpeg; returns its exit status (-1: killed / not started).
  int Reap(bool kill_first) {
    if (pipe_fd >= 0) {
      ::close(pipe_fd);
      pipe_fd = -1;
    }
    if (child <= 0) return -1;
    if (kill_first) ::kill(child, SIGKILL);
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    child = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void RemoveTemp() {
    if (opt.frames_dir) RemoveTree(temp);
    else ::unlink(temp.c_str());
    if (!log.empty()) ::unlink(log.c_str());
  }
};

VideoWriter::VideoWriter(const VideoOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.opt = options;
  const VideoOptions& o = I.opt;
  const std::string what = o.frames_dir ? "frames directory" : "video";

  // 1. Arguments.
  if (o.path.empty()) throw InputError(what + ": no output path given");
  if (o.width < 16 || o.height < 16 || o.width > 7680 || o.height > 7680 || o.width % 2 || o.height % 2)
    throw InputError(InputMessage(o.path, 0, "size", "expected even width and height in 16..7680, got " +
                                                         std::to_string(o.width) + "x" + std::to_string(o.height)));
  if (!std::isfinite(o.fps) || o.fps <= 0 || o.fps > 240)
    throw InputError(InputMessage(o.path, 0, "fps", "expected a frame rate in (0, 240], got " + std::to_string(o.fps)));
  if (o.crf < 0 || o.crf > 51) throw InputError(InputMessage(o.path, 0, "--crf", "expected 0..51, got " + std::to_string(o.crf)));
  if (o.queue_frames < 1) throw InputError(InputMessage(o.path, 0, "queue_frames", "expected >= 1"));
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                         "medium", "slow", "slower", "veryslow", "placebo"};
  if (std::find(std::begin(kPresets), std::end(kPresets), o.preset) == std::end(kPresets)) {
    std::string names;
    for (const char* name : kPresets) names += std::string(names.empty() ? "" : ", ") + name;
    throw InputError(InputMessage(o.path, 0, "--x264-preset",
                                  "expected an x264 preset (" + names + "), got '" + o.preset + "'"));
  }

  // 2. The target's directory must exist and be writable.
  std::string dir, base;
  SplitPath(o.path, &dir, &base);
  if (base.empty() || base == "." || base == "..")
    throw InputError(InputMessage(o.path, 0, "", "expected a file name"));
  if (!IsDir(dir)) throw InputError(InputMessage(o.path, 0, "", "directory '" + dir + "' does not exist"));
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    throw InputError(InputMessage(o.path, 0, "", "directory '" + dir + "' is not writable"));
  I.target = o.path;
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(g_serial++);

  if (o.frames_dir) {
    if (Exists(o.path) && !(IsDir(o.path) && DirEmpty(o.path)))
      throw InputError(InputMessage(o.path, 0, "", "exists and is not an empty directory"));
    I.temp = dir + "/." + base + ".part-" + tag;
    if (::mkdir(I.temp.c_str(), 0755) != 0)
      throw InputError(InputMessage(o.path, 0, "", std::string("cannot create a directory: ") + std::strerror(errno)));
  } else {
    if (IsDir(o.path)) throw InputError(InputMessage(o.path, 0, "", "is a directory, expected a video file"));
    if (const std::string bad = OutputTargetProblem(o.path); !bad.empty())
      throw InputError(InputMessage(o.path, 0, "", bad));
    const std::string ffmpeg = FindProgram(o.ffmpeg);
    if (ffmpeg.empty())
      throw InputError("video: '" + o.ffmpeg + "' not found on PATH (install ffmpeg to write videos)");
    const size_t dot = base.rfind('.');
    const std::string ext = dot == std::string::npos || dot == 0 ? ".mp4" : base.substr(dot);
    I.temp = dir + "/." + base + ".part-" + tag + ext;
    I.log = dir + "/." + base + ".part-" + tag + ".log";

    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("video: pipe failed");
    char size[32], fps[32], crf[8];
    std::snprintf(size, sizeof size, "%dx%d", o.width, o.height);
    std::snprintf(fps, sizeof fps, "%.6g", o.fps);
    std::snprintf(crf, sizeof crf, "%d", o.crf);
    std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                     "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", fps,
                                     "-i", "pipe:0", "-an", "-c:v", "libx264", "-preset", o.preset,
                                     "-crf", crf, "-pix_fmt", "yuv420p", "-movflags", "+faststart", I.temp};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, I.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      ::unlink(I.log.c_str());
      throw std::runtime_error(std::string("video: cannot start ffmpeg: ") + std::strerror(rc));
    }
    I.child = pid;
    I.pipe_fd = fds[1];
  }
  I.frame_bytes = static_cast<size_t>(o.width) * o.height * 3;
  I.worker = std::thread([&I] { I.Run(); });
}

VideoWriter::~VideoWriter() {
  if (!impl_->done) Abort();
}

void VideoWriter::Write(const uint8_t* rgb) {
  Impl& I = *impl_;
  if (I.done) throw std::runtime_error("video: Write after Finish");
  std::vector<uint8_t> buf;
  {
    std::unique_lock<std::mutex> lk(I.mu);
    I.cv_space.wait(lk, [&] { return static_cast<int>(I.queue.size()) < I.opt.queue_frames || I.failed; });
    if (I.failed) throw WriteError("video " + I.target + ": " + I.error);
    if (!I.pool.empty()) {
      buf = std::move(I.pool.back());
      I.pool.pop_back();
    }
  }
  buf.resize(I.frame_bytes);
  std::memcpy(buf.data(), rgb, I.frame_bytes);
  {
    std::lock_guard<std::mutex> lk(I.mu);
    I.queue.push_back(std::move(buf));
  }
  I.cv_work.notify_one();
  ++I.queued;
  if (I.progress) I.progress(I.queued);
}

void VideoWriter::Finish() {
  Impl& I = *impl_;
  if (I.done) return;
  I.StopWorker(false);
  std::string err = I.failed ? I.error : "";
  if (!I.opt.frames_dir) {
    const int status = I.Reap(false);
    if (err.empty() && status != 0) err = "ffmpeg failed (exit " + std::to_string(status) + ")";
    if (!err.empty()) {
      const std::string t = Tail(I.log);
      if (!t.empty()) err += ": " + t;
    }
  }
  if (err.empty()) {
    if (I.opt.frames_dir && IsDir(I.target)) ::rmdir(I.target.c_str());  // empty (checked up front)
    if (!I.opt.frames_dir && !OutputTargetProblem(I.target).empty())
      err = "the target is no longer a regular file: " + OutputTargetProblem(I.target);
    else if (::rename(I.temp.c_str(), I.target.c_str()) != 0)
      err = std::string("cannot move the output into place: ") + std::strerror(errno);
  }
  I.done = true;
  if (!err.empty()) {
    I.RemoveTemp();
    throw WriteError("video " + I.target + ": " + err);
  }
  if (!I.log.empty()) ::unlink(I.log.c_str());
}

void VideoWriter::Abort() {
  Impl& I = *impl_;
  if (I.done) return;
  // Kill ffmpeg first so that a worker blocked in write() gets EPIPE and returns.
  if (I.child > 0) ::kill(I.child, SIGKILL);
  I.StopWorker(true);
  I.Reap(false);
  I.RemoveTemp();
  I.done = true;
}

void VideoWriter::set_progress(std::function<void(int64_t)> cb) { impl_->progress = std::move(cb); }
int64_t VideoWriter::frames_written() const { return impl_->written; }
const VideoOptions& VideoWriter::options() const { return impl_->opt; }

}  // namespace skystop::render
