// `skystop play`: the interactive teleop game in an SDL2 window. A raylib-style loop:
//   init; while (running) { events -> input; game.Update(input, frame time); draw; swap; }
// The physics advances in whole fixed steps from an accumulator of wall time (capped), so it
// does not depend on the frame rate; with --script the frame time is exactly 1/60 s and the
// run is deterministic. Wall clock and real devices are read here and in app/game only.
#include "app/campaign.h"
#include "app/commands.h"
#include "app/report.h"
#include "app/game/game.h"
#include "app/game/input.h"
#include "app/game/session.h"
#include "app/game/sound.h"
#include "app/io.h"
#include "engine/assets.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/render/image_io.h"
#include "engine/render/sdl_window.h"

#include <SDL.h>

#include <spawn.h>
#include <csignal>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cstring>

extern char** environ;
#include <algorithm>
#include <cctype>
#include <cstdio>

#include <sys/resource.h>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

namespace skystop::app {
namespace {

struct PlayOptions {
  std::string world = "forest", safety = "on", input = "auto", op = "player", size = "1280x720",
              script, gamepad, screenshot, tutorial;
  bool fullscreen = false, bench = false, no_record = false, legend = false, mute = false, no_tutorial = false;
  uint64_t seed = 1;
  double max_speed = 2.0;
  double forest_density = 1.0;
  double render_scale = 1.0;
  long frames = 0;
  std::vector<std::string> sets, faults;
};

void ParseSize(const std::string& s, int* w, int* h) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') || a < 16 || b < 16 ||
      a > 7680 || b > 4320)
    throw InputError("--size: expected WxH (16..7680 x 16..4320), got '" + s + "'");
  *w = a;
  *h = b;
}

std::string Stamp(const char* fmt) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, fmt, &tm);
  return buf;
}

bool ValidOperator(const std::string& s) {
  if (s.empty() || s.size() > 64 || s[0] == '.') return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}


/// The game's options from the flags (validated; a bad --world fails when the game loads it).
game::GameOptions GameOptionsFrom(const PlayOptions& o) {
  game::GameOptions go;
  const std::vector<std::string> builtin = BuiltinWorlds();
  const auto it = std::find(builtin.begin(), builtin.end(), o.world);
  if (it != builtin.end()) {
    go.arena = static_cast<int>(it - builtin.begin());
  } else {
    go.arenas.insert(go.arenas.begin(), o.world);
    go.arena = 0;
  }
  go.safety = ParseMode(o.safety, "--safety");
  go.max_speed = o.max_speed;
  go.legend = o.legend;
  go.mute = o.mute;
  go.forest_density = o.forest_density;
  go.overrides = ParseSetsAndFaults(o.sets, o.faults);
  for (const Override& v : go.overrides)
    if (v.section == "operator") throw InputError("--set " + v.Text() + ": operator.* does not apply to play (the pilot is you)");
  go.seed = o.seed;
  go.operator_name = o.op;
  if (!o.no_record && !o.bench) go.sessions_root = game::SessionsRoot();
  go.stamp = [] { return Stamp("%Y%m%d-%H%M%S"); };
  go.started = [] { return Stamp("%Y-%m-%d %H:%M:%S"); };
  if (o.bench) go.countdown = 0;
  // The tutorial: offered to an operator not yet through it, live; a script or the benchmark
  // plays the same whatever the sessions root holds, so it gets the tutorial only when asked.
  using T = game::GameOptions::Tutorial;
  if (o.no_tutorial && !o.tutorial.empty())
    throw InputError("--no-tutorial and --tutorial " + o.tutorial + ": give one of them");
  const std::string t = o.no_tutorial ? "off" : o.tutorial.empty() ? (o.script.empty() && !o.bench ? "auto" : "off") : o.tutorial;
  if (t == "auto") go.tutorial = T::kAuto;
  else if (t == "on") go.tutorial = T::kOn;
  else if (t == "off") go.tutorial = T::kOff;
  else throw InputError("--tutorial: expected auto, on or off, got '" + o.tutorial + "'");
  return go;
}

void CheckPlayFlags(const PlayOptions& o, int* w, int* h) {
  if (!o.screenshot.empty()) RequireExtension(o.screenshot, "--screenshot", ".png", "a PNG image");
  if (const std::string bad = o.screenshot.empty() ? "" : OutputTargetProblem(o.screenshot); !bad.empty())
    throw InputError("--screenshot " + o.screenshot + ": " + bad);
  ParseSize(o.size, w, h);
  if (!ValidOperator(o.op))
    throw InputError("--operator: expected a name of letters, digits, '-', '_' or '.', got '" + o.op + "'");
  if (o.frames < 0) throw InputError("--max-frames: expected a number of frames >= 0");
  if (!(o.render_scale >= 0.25 && o.render_scale <= 1.0))
    throw InputError("--render-scale: expected a number in [0.25, 1], got " + std::to_string(o.render_scale));
}

/// The calling thread's CPU time, ms.
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/// This process's CPU time, all threads (llvmpipe's rasterisers included), ms.
double CpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

/// `play --bench`: where each frame's time went, and the summary lines.
struct FrameTimes {
  std::vector<double> frame_ms, delay_us, update_ms, build_ms, draw_ms, swap_ms;
  std::vector<double> update_cpu_ms, build_cpu_ms;  ///< the main thread's CPU time (no preemption in it)
  double cpu0 = 0;
  void Print(int w, int h) const {
    std::printf("frames %zu at %dx%d: frame time median %.2f ms, p99 %.2f ms; "
                "input sample to physics step done median %.0f us, p99 %.0f us\n",
                frame_ms.size(), w, h, Percentile(frame_ms, 0.5), Percentile(frame_ms, 0.99),
                Percentile(delay_us, 0.5), Percentile(delay_us, 0.99));
    std::printf("cpu time per frame (all threads): %.2f ms\n",
                (CpuMs() - cpu0) / static_cast<double>(std::max<size_t>(frame_ms.size() - 1, 1)));
    std::printf("median per phase: simulation %.2f ms, scene %.2f ms, GL submit %.2f ms, "
                "swap (rasterise and present) %.2f ms\n",
                Percentile(update_ms, 0.5), Percentile(build_ms, 0.5), Percentile(draw_ms, 0.5),
                Percentile(swap_ms, 0.5));
    std::printf("p99 per phase: simulation %.2f ms, scene %.2f ms, GL submit %.2f ms, swap %.2f ms\n",
                Percentile(update_ms, 0.99), Percentile(build_ms, 0.99), Percentile(draw_ms, 0.99),
                Percentile(swap_ms, 0.99));
    std::printf("main thread's cpu time, median / p99: simulation %.2f / %.2f ms, scene %.2f / %.2f ms "
                "(wall minus cpu is time the thread waited for a core)\n",
                Percentile(update_cpu_ms, 0.5), Percentile(update_cpu_ms, 0.99), Percentile(build_cpu_ms, 0.5),
                Percentile(build_cpu_ms, 0.99));
    std::printf("(input is sampled once per frame and applied to every physics step of that frame: "
                "the stick reaches the physics within the same frame)\n");
  }
};

/// Where a frame's input comes from: a script (1/60 s a frame), the benchmark's straight
/// flight (1/60 s a frame: every run draws the same frames), or the live devices (wall time).
struct InputSource {
  game::ScriptInput* script = nullptr;
  game::DeviceInput* dev = nullptr;
  bool bench = false;
  double script_clock = 0;
  long last_us = WallMicros();
  game::InputFrame Next(long frame, long now_us, double* frame_dt) {
    constexpr double kScriptFrame = 1.0 / 60.0;
    game::InputFrame in;
    if (script) {
      in = script->Frame(script_clock);
      *frame_dt = kScriptFrame;
      script_clock += kScriptFrame;
    } else if (bench) {
      if (frame == 0) in.actions.push_back(game::Action::kConfirm);
      in.sticks[game::Axis::kForward] = 0.6;
      in.sticks[game::Axis::kYaw] = 0.1;
      in.source = "bench";
      *frame_dt = kScriptFrame;
    } else {
      in = dev->Sample();
      *frame_dt = std::min(0.25, (now_us - last_us) * 1e-6);  // a stall (window drag) is not simulated
    }
    last_us = now_us;
    return in;
  }
};

/// The window, with the swap interval each kind of run wants; null (after saying why) when
/// there is no display.
std::unique_ptr<render::SdlWindow> OpenWindow(const PlayOptions& o, int w, int h, bool paced) {
  std::unique_ptr<render::SdlWindow> win;
  try {
    render::GlRendererOptions ro;
    ro.render_scale = static_cast<float>(o.render_scale);
    win = std::make_unique<render::SdlWindow>("skystop play", w, h, ro, true);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "skystop play: %s (no display? try SDL_VIDEODRIVER=offscreen)\n", e.what());
    return nullptr;
  }
  if (o.fullscreen) SDL_SetWindowFullscreen(win->window(), SDL_WINDOW_FULLSCREEN_DESKTOP);
  // Vsync paces the live game; scripted and benchmark runs go as fast as they can.
  // Live: adaptive vsync where the driver has it (a frame that misses the refresh is shown
  // at once instead of waiting a whole refresh, which would halve the rate), else vsync.
  if (!paced) SDL_GL_SetSwapInterval(0);
  else if (SDL_GL_SetSwapInterval(-1) != 0) SDL_GL_SetSwapInterval(1);
  return win;
}

/// Videos of finished flights, asked for on the result screen: each is `skystop replay
/// SESSION --video SESSION/flight.mp4` in a child process (its own OSMesa context, off the
/// game's thread and GL context), its stderr in SESSION/flight.log. Play waits for them
/// before it exits, so no video is left half-written.
class VideoJobs {
 public:
  /// Starts one; returns the status line for the game.
  std::string Start(const std::string& session) {
    const std::string exe = SelfExe(), mp4 = session + "/flight.mp4", log = session + "/flight.log";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> args = {"skystop", "replay", session, "--video", mp4, "--quiet"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return "video NOT saved: cannot start skystop replay (" + std::string(std::strerror(rc)) + ")";
    jobs_.push_back({pid, mp4, log});
    return "saving the video: " + mp4 + " ...";
  }
  /// The status of a job that has finished since the last call ("" : none).
  std::string Poll(bool wait) {
    for (size_t i = 0; i < jobs_.size(); ++i) {
      int status = 0;
      const pid_t r = waitpid(jobs_[i].pid, &status, wait ? 0 : WNOHANG);
      if (r == 0) continue;
      const Job j = jobs_[i];
      jobs_.erase(jobs_.begin() + static_cast<long>(i));
      if (r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        std::remove(j.log.c_str());  // nothing to say
        return "video saved: " + j.mp4;
      }
      return "video NOT saved (see " + j.log + ")";
    }
    return "";
  }
  bool busy() const { return !jobs_.empty(); }
  /// Stops the videos still being made (SIGTERM: each removes its temporary) and waits for
  /// them; returns how many were stopped.
  size_t StopAll() {
    for (const Job& j : jobs_) kill(j.pid, SIGTERM);
    const size_t n = jobs_.size();
    for (const Job& j : jobs_) {
      int status = 0;
      waitpid(j.pid, &status, 0);
    }
    jobs_.clear();
    return n;
  }

 private:
  static std::string SelfExe() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    return n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string("skystop");
  }
  struct Job {
    pid_t pid;
    std::string mp4, log;
  };
  std::vector<Job> jobs_;
};

/// The frame loop: input, update, scene, draw, swap, until the game quits (or --max-frames,
/// or the benchmark's frames).
long RunFrames(const PlayOptions& o, game::Game* game, render::SdlWindow* win, InputSource* src, FrameTimes* times,
               VideoJobs* videos, game::AudioOut* audio) {
  render::Scene scene;
  long frame = 0;
  const long bench_frames = o.frames > 0 ? o.frames : 600;
  while (game->phase() != game::Phase::kQuit) {
    if (Interrupted()) {  // SIGINT / SIGTERM: a flight in progress ends as a quit, recorded
      game->Quit();
      break;
    }
    SDL_Event e;  // every pending event, then one sample for this frame
    bool quit = false;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) quit = true;
      if (src->dev) src->dev->HandleEvent(e);
    }
    const long t0 = WallMicros();
    const double c0 = ThreadCpuMs();
    double frame_dt = 0;
    game::InputFrame in = src->Next(frame, t0, &frame_dt);
    if (quit) in.actions.push_back(game::Action::kQuit);
    game->Update(in, frame_dt);
    audio->Feed(game->cues(), game->clock(), game->muted());  // never waits for the device
    if (const std::string v = game->TakeVideoRequest(); !v.empty()) game->SetVideoStatus(videos->Start(v));
    if (videos->busy())
      if (const std::string done = videos->Poll(false); !done.empty()) game->SetVideoStatus(done);
    const long t1 = WallMicros();
    const double c1 = ThreadCpuMs();
    if (o.bench && game->last_steps() > 0) times->delay_us.push_back(static_cast<double>(t1 - t0));
    if (game->phase() == game::Phase::kQuit) break;
    int dw = 0, dh = 0;
    win->Size(&dw, &dh);
    game->BuildFrame(dw, dh, &scene);
    const long t2 = WallMicros();
    const double c2 = ThreadCpuMs();
    const bool last = o.frames > 0 && frame + 1 >= o.frames;
    std::vector<uint8_t> rgb;
    win->Draw(scene, last && !o.screenshot.empty() ? &rgb : nullptr);
    if (!rgb.empty()) render::WritePng(o.screenshot, dw, dh, rgb.data());  // throws: the exit says so
    const long t3 = WallMicros();
    win->Swap();
    ++frame;
    if (o.bench) {
      const long t4 = WallMicros();
      if (frame == 1) times->cpu0 = CpuMs();
      times->frame_ms.push_back((t4 - t0) * 1e-3);
      times->update_ms.push_back((t1 - t0) * 1e-3);
      times->build_ms.push_back((t2 - t1) * 1e-3);
      times->update_cpu_ms.push_back(c1 - c0);
      times->build_cpu_ms.push_back(c2 - c1);
      times->draw_ms.push_back((t3 - t2) * 1e-3);
      times->swap_ms.push_back((t4 - t3) * 1e-3);
      if (frame >= bench_frames || game->phase() == game::Phase::kResult) break;
    }
    if (o.frames > 0 && frame >= o.frames) {
      game->Quit();
      break;
    }
  }
  return frame;
}

int Play(const PlayOptions& o) {
  try {
    int w = 0, h = 0;
    CheckPlayFlags(o, &w, &h);
    const game::InputMode mode = game::ParseInputMode(o.input);
    const std::string pad_file = o.gamepad.empty() ? AssetPath("gamepad.yaml") : o.gamepad;
    const game::GamepadConfig pad = game::LoadGamepadConfig(pad_file);
    std::unique_ptr<game::ScriptInput> script;
    if (!o.script.empty()) script = std::make_unique<game::ScriptInput>(o.script);
    game::Game game(GameOptionsFrom(o));  // loads the arena: a bad --world fails here, before any window

    // SIGINT and SIGTERM stay ours (main's flag, polled by the frame loop), not SDL's quit event.
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
    if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS) != 0)
      throw std::runtime_error(std::string("SDL init failed: ") + SDL_GetError());
    struct SdlQuit {
      ~SdlQuit() { SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER | SDL_INIT_EVENTS); }
    } sdl_quit;
    std::unique_ptr<render::SdlWindow> win = OpenWindow(o, w, h, !script && !o.bench);
    if (!win) return 1;
    std::unique_ptr<game::DeviceInput> dev;
    if (!script && !o.bench) dev = std::make_unique<game::DeviceInput>(pad, mode);
    if (dev && mode == game::InputMode::kGamepad && !dev->has_controller())
      std::fprintf(stderr, "skystop play: --input gamepad: no game controller found; the vehicle hovers until one is "
                           "plugged in (--input keyboard flies with the keys; skystop gamepad shows what a pad sends)\n");
    std::fprintf(stderr, "skystop play: %s, %s\n", win->Description().c_str(),
                 script ? "scripted input" : o.bench ? "benchmark" : dev->has_controller() ? "gamepad" : "keyboard");
    InputSource src;
    src.script = script.get();
    src.dev = dev.get();
    src.bench = o.bench;
    FrameTimes times;
    VideoJobs videos;
    // The sound track on the game clock: a live game plays it as it goes; a script or the
    // benchmark (faster than real time) has every sample of it played, in order.
    std::string no_sound;
    game::AudioOut audio(script || o.bench ? game::AudioOut::Pacing::kTimeline : game::AudioOut::Pacing::kLive,
                         &no_sound);
    if (!no_sound.empty()) std::fprintf(stderr, "skystop play: %s\n", no_sound.c_str());
    const long frames = RunFrames(o, &game, win.get(), &src, &times, &videos, &audio);
    if (game.phase() != game::Phase::kQuit) game.Quit();
    if (Interrupted()) {
      std::string kept;
      for (const std::string& s : game.sessions()) kept += (kept.empty() ? "" : ", ") + s;
      kept = kept.empty() ? "no flight was recorded" : "the flights are recorded (one in progress as quit): " + kept;
      if (const size_t n = videos.StopAll(); n > 0)
        kept += "; " + std::to_string(n) + " flight video" + (n > 1 ? "s" : "") + " being made stopped, none half-written";
      throw Interruption(kept);
    }
    if (videos.busy()) std::fprintf(stderr, "skystop play: finishing the flight videos ...\n");
    while (videos.busy()) std::printf("%s\n", videos.Poll(true).c_str());
    if (o.bench) {
      int dw = 0, dh = 0;
      win->Size(&dw, &dh);
      times.Print(dw, dh);
    }
    for (const std::string& s : game.sessions()) std::printf("session recorded: %s\n", s.c_str());
    std::printf("frames %ld, phases:", frames);
    for (game::Phase p : game.history()) std::printf(" %s", game::PhaseName(p));
    std::printf("\n");
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "skystop play: %s\n", e.what());
    return 2;
  }
}

}  // namespace

void RegisterPlay(CLI::App& root, std::vector<Command>* commands) {
  auto o = std::make_shared<PlayOptions>();
  CLI::App* sub = root.add_subcommand("play", "Fly the quadrotor yourself in a window (gamepad or keyboard)");
  sub->add_option("--world", o->world, "forest | warehouse | a world file")->capture_default_str();
  sub->add_option("--safety", o->safety, "off | on | brake | limiter")->capture_default_str();
  sub->add_option("--input", o->input, "auto | gamepad | keyboard")->capture_default_str();
  sub->add_option("--operator", o->op, "your name: sessions are recorded under it")->capture_default_str();
  sub->add_option("--size", o->size, "window size WxH")->capture_default_str();
  sub->add_flag("--fullscreen", o->fullscreen, "full-screen window");
  sub->add_flag("--legend", o->legend, "show the legend of the safety overlay's symbols (L toggles it)");
  sub->add_flag("--mute", o->mute, "start with the sound off (M toggles it)");
  sub->add_option("--seed", o->seed, "arena and sensor seed")->check(SeedCheck())->capture_default_str();
  sub->add_option("--max-speed", o->max_speed, "full-stick forward/sideways speed (m/s)")
      ->check(DecimalCheck())->capture_default_str();
  AddSetOption(sub, &o->sets, &o->faults);
  sub->add_option("--forest-density", o->forest_density,
                  "scale on a forest arena's number of trunks (0.25..2; also on the start screen)")
      ->check(DecimalCheck())
      ->capture_default_str();
  sub->add_option("--gamepad", o->gamepad, "gamepad settings file (default assets/gamepad.yaml)");
  sub->add_option("--script", o->script, "timed synthetic input events (CSV t,input,value or YAML) instead of devices");
  sub->add_option("--max-frames", o->frames, "quit after N frames (--frames is a directory of PNGs in run)");
  sub->add_option("--screenshot", o->screenshot, "with --max-frames: save the last frame as this PNG");
  sub->add_flag("--no-record", o->no_record, "do not record the flights as training sessions");
  sub->add_option("--tutorial", o->tutorial,
                  "the guided first flight: auto (once per operator; the default, but off with --script or --bench), "
                  "on (again) or off");
  sub->add_flag("--no-tutorial", o->no_tutorial, "skip the first-flight tutorial (as --tutorial off; K skips it in the game)");
  sub->add_option("--render-scale", o->render_scale,
                  "resolution of the 3-D view relative to the window (0.25..1; the HUD stays sharp)")
      ->check(DecimalCheck())
      ->capture_default_str();
  sub->add_flag("--bench", o->bench, "measure frame time and input-to-physics delay on a scripted flight");
  sub->footer("Examples: skystop play\n"
              "          skystop play --world warehouse --safety off --operator ana --input gamepad\n"
              "          skystop play --set safety.beta=0.4 --fault wind.speed=3   (a windy what-if)");
  commands->push_back({sub, [o] { return Play(*o); }});
}

}  // namespace skystop::app
