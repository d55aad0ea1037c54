#include "app/game/game.h"

#include "app/trial_frame.h"
#include "engine/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>

namespace skystop::game {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Fmt(const char* f, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* f, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

/// Whole degrees in [0, 360) (359.7 shows as 000, not 360).
double WrapDeg(double deg) {
  deg = std::fmod(std::round(deg), 360.0);
  if (deg < 0) deg += 360.0;
  return deg == 0.0 ? 0.0 : deg;  // never -0 ("heading -00 deg")
}

}  // namespace

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kStart: return "start";
    case Phase::kCountdown: return "countdown";
    case Phase::kFlight: return "flight";
    case Phase::kPaused: return "paused";
    case Phase::kResult: return "result";
    case Phase::kQuit: return "quit";
    case Phase::kTutorial: return "tutorial";
  }
  return "?";
}

StickCommand ScaleSticks(const Sticks& s, const TeleopParams& teleop, double max_speed) {
  StickCommand c;
  c.forward = s[Axis::kForward] * max_speed;
  c.left = s[Axis::kLeft] * max_speed;
  c.up = s[Axis::kUp] * teleop.vertical_speed;
  c.yaw_rate = s[Axis::kYaw] * teleop.yaw_rate;
  return c;
}

ScoreCard ScoreFlight(const TrialSummary& s, double max_time, double progress, bool quit) {
  ScoreCard c;
  c.quit = quit;
  if (quit) return c;  // 0: quitting never scores
  const bool goal = s.outcome == "success";
  auto term = [&](const std::string& what, double points) { c.terms.push_back({what, std::lround(points)}); };
  if (goal) {
    term("goal reached", 1000);
    term(Fmt("time bonus, %.0f s under the limit", std::max(0.0, max_time - s.time_s)),
         5.0 * std::max(0.0, max_time - s.time_s));
  }
  const double p = std::clamp(progress, 0.0, 1.0);
  term(Fmt("progress, %.0f %% of the way", 100 * p), 400.0 * p);
  term(Fmt("speed, %.2f m/s mean", s.mean_speed_mps), 100.0 * s.mean_speed_mps);
  if (s.collided) term("collision", -300);
  if (!s.stops.empty()) term(Fmt("%zu safety stop%s", s.stops.size(), s.stops.size() == 1 ? "" : "s"),
                             -25.0 * static_cast<double>(s.stops.size()));
  long sum = 0;
  for (const auto& t : c.terms) sum += t.points;
  c.total = std::max(1L, sum);
  return c;
}

double GoalProgress(const Trial& trial) {
  const World& w = trial.world();
  const double start = std::max(1e-6, (w.start_W - w.goal_W).norm() - w.goal_radius);
  double closest = (trial.body().p_W - w.goal_W).norm();
  for (const TrajectoryRow& r : trial.Trajectory()) closest = std::min(closest, (r.p - w.goal_W).norm());
  return std::clamp(1.0 - std::max(0.0, closest - w.goal_radius) / start, 0.0, 1.0);
}

Game::Game(GameOptions options) : opt_(std::move(options)) {
  if (opt_.arenas.empty()) throw InputError("--world: no arena");
  if (!(opt_.forest_density >= 0.25 && opt_.forest_density <= 2.0))
    throw InputError("--forest-density: expected a scale in [0.25, 2], got " + std::to_string(opt_.forest_density));
  if (!(opt_.max_speed > 0) || opt_.max_speed > 10)
    throw InputError("--max-speed: expected a speed in (0, 10] m/s, got " + std::to_string(opt_.max_speed));
  opt_.arena = std::clamp(opt_.arena, 0, static_cast<int>(opt_.arenas.size()) - 1);
  legend_ = opt_.legend;
  muted_ = opt_.mute;
  guidance_cache_.per_call = 4;  // a new map's 16 judgements over 4 frames (one scan period): even frames
  LoadArena();
  BeginTutorialIfDue();
  history_.push_back(phase_);
}

Game::~Game() = default;

void Game::Enter(Phase p) {
  phase_ = p;
  history_.push_back(p);
}

void Game::LoadArena() {
  WorldOptions wo;
  wo.forest_density = opt_.forest_density;
  world_ = LoadWorld(opt_.arenas[opt_.arena], opt_.seed, wo);
  rig_.Reset();
  UpdateBest();
}

void Game::UpdateBest() {
  if (opt_.sessions_root.empty()) {
    best_ = "-- (flights are not recorded)";
    return;
  }
  SessionInfo here;
  here.world_name = world_.name;
  here.forest_density = HasForestGenerator(world_) ? opt_.forest_density : 1.0;
  const std::string arena = ArenaLabel(here), mode = MethodName(opt_.safety);
  long score = -1;
  double time = std::numeric_limits<double>::infinity();
  try {
    for (const Session& s : ListSessions(opt_.sessions_root, opt_.operator_name)) {
      if (ArenaLabel(s.info) != arena || ModesFlown(s.info) != mode) continue;
      score = std::max(score, s.info.score);
      if (s.outcome == "success") time = std::min(time, s.time_s);
    }
  } catch (const std::exception& e) {
    best_ = std::string("-- (") + e.what() + ")";
    return;
  }
  if (score < 0) best_ = "-- (no flight yet in this arena with safety " + mode + ")";
  else if (std::isfinite(time)) best_ = Fmt("score %ld, time %.2f s (safety %s)", score, time, mode.c_str());
  else best_ = Fmt("score %ld, no goal reached yet (safety %s)", score, mode.c_str());
}

void Game::Quit() {
  if (phase_ == Phase::kFlight || phase_ == Phase::kPaused) EndFlight(true);
  Enter(Phase::kQuit);
}

void Game::StartCountdown() {
  countdown_left_ = opt_.countdown;
  if (countdown_left_ > 1e-9) cues_.push_back({Cue::kCountdown, clock_});
  trial_.reset();
  rig_.Reset();
  Enter(Phase::kCountdown);
}

void Game::StartFlight() {
  const bool tutorial = phase_ == Phase::kTutorial;  // its own safe setting, and it stays in its phase
  if (tutorial) {
    config_ = TutorialConfig();
  } else {
    config_ = MakeTrialConfig(opt_.arenas[opt_.arena], "player", opt_.safety, opt_.seed, opt_.max_time, opt_.overrides);
    config_.world = world_;  // with the start screen's forest density
    config_.vehicle.teleop.forward_speed = opt_.max_speed;
    config_.vehicle.teleop.lateral_speed = opt_.max_speed;
  }
  *sticks_ = StickCommand{};
  trial_ = std::make_unique<Trial>(config_, std::make_unique<LivePilot>(sticks_));
  inputs_.clear();
  safety_changes_.clear();
  checkpoints_.clear();
  next_checkpoint_t_ = 0;
  rewinds_ = 0;
  recent_.clear();
  acc_ = 0;
  track_.clear();
  voxels_.clear();
  voxels_seen_ = 0;
  next_track_t_ = 0;
  prev_p_ = trial_->body().p_W;
  prev_q_ = trial_->body().q_WB;
  cue_watch_.Reset(*trial_);
  debrief_ = DebriefRecorder{};
  debrief_.Observe(*trial_);  // its dt, before the first step (as the replay's on_step)
  if (!tutorial) Enter(Phase::kFlight);
}

void Game::EndFlight(bool aborted) {
  if (!trial_) return;
  if (!trial_->Done()) trial_->Abort("timeout");
  const TrialSummary& s = trial_->Summary();
  const double max_time = trial_->config().max_time;
  result_lines_.clear();
  last_session_.clear();
  std::string outcome = s.outcome;
  if (aborted) outcome += " (ended by the player)";
  result_lines_.push_back("RESULT: " + outcome);
  result_lines_.push_back(Fmt("time %.2f s   collisions %d   stops %zu", s.time_s, s.collided ? 1 : 0, s.stops.size()));
  if (std::isfinite(s.min_obstacle_distance_m))
    result_lines_.push_back(Fmt("closest approach %.2f m   mean speed %.2f m/s", s.min_obstacle_distance_m, s.mean_speed_mps));
  else
    result_lines_.push_back(Fmt("closest approach --   mean speed %.2f m/s", s.mean_speed_mps));
  result_lines_.push_back(Fmt("interventions %zu stops, %.1f s under the safety net's control", s.stops.size(),
                              s.intervention_time_s));
  const double progress = GoalProgress(*trial_);
  score_ = ScoreFlight(s, max_time, progress, aborted);
  result_lines_.push_back(Fmt("SCORE %ld", score_.total));
  if (score_.quit) result_lines_.push_back("  quit: no score (a flight flown to its end always scores)");
  for (const ScoreCard::Term& t : score_.terms) result_lines_.push_back(Fmt("  %+6ld  %s", t.points, t.what.c_str()));
  for (const std::string& l : DebriefLines(debrief_.debrief())) result_lines_.push_back(l);
  if (!opt_.sessions_root.empty()) {
    SessionInfo info = DescribeTrial(trial_->config(), opt_.arenas[opt_.arena], opt_.operator_name, opt_.max_speed);
    info.steps = static_cast<long>(inputs_.size());
    info.safety_changes = safety_changes_;
    info.forest_density = HasForestGenerator(world_) ? opt_.forest_density : 1.0;
    info.aborted = aborted;
    info.input = input_source_;
    info.started = opt_.started ? opt_.started() : "";
    info.rewinds = rewinds_;
    info.score = score_.total;
    info.progress = progress;
    try {
      std::string figure_note;
      auto debrief_files = [&](const std::string& dir) {
        figure_note = WriteDebriefFiles(dir, debrief_.debrief(), info, *trial_);
      };
      sessions_.push_back(WriteSession(opt_.sessions_root, opt_.stamp ? opt_.stamp() : "session", info, inputs_,
                                       *trial_, debrief_files));
      last_session_ = sessions_.back();
      result_lines_.push_back("recorded: " + sessions_.back());
      if (!figure_note.empty()) result_lines_.push_back("debrief.png NOT drawn: " + figure_note);
      UpdateBest();
    } catch (const std::exception& e) {
      result_lines_.push_back(std::string("NOT recorded: ") + e.what());
    }
  }
  if (s.collided)
    result_lines_.push_back(Fmt("hit %s at %.2f s: the last %.0f s, replayed from a camera that sees it",
                                s.collision.object.c_str(), s.collision.t, kCollisionReplaySeconds));
  replay_clock_ = 0;
  video_status_.clear();
  result_lines_.push_back("Enter/A: fly again   N/RB: next arena   Esc/B: menu");
  if (!last_session_.empty()) result_lines_.push_back("V/left stick: save this flight as a video");
  if (!aborted && s.collided && !checkpoints_.empty())
    result_lines_.push_back(Fmt("Backspace/LB: rewind %.0f s and fly on", kRewindSeconds));
  Enter(Phase::kResult);
}

bool Game::CanRewind() const {
  return phase_ == Phase::kResult && trial_ && trial_->Summary().collided && !checkpoints_.empty();
}

void Game::KeepCheckpoint() {
  if (trial_->t() + 1e-9 < next_checkpoint_t_) return;
  const size_t keep = static_cast<size_t>(std::ceil(kRewindSeconds / kCheckpointPeriod)) + 2;
  if (checkpoints_.size() < keep) {
    checkpoints_.push_back(std::unique_ptr<Checkpoint>(new Checkpoint{trial_->Save(), 0, 0, 0, 0, {}}));
  } else {  // the oldest one's buffers take the new state (no allocation, no page faults)
    checkpoints_.push_back(std::move(checkpoints_.front()));
    checkpoints_.pop_front();
    trial_->SaveTo(&checkpoints_.back()->state);
  }
  Checkpoint& c = *checkpoints_.back();
  c.inputs = inputs_.size();
  c.safety_changes = safety_changes_.size();
  c.track = track_.size();
  c.next_track_t = next_track_t_;
  c.debrief = debrief_;
  next_checkpoint_t_ += kCheckpointPeriod;
}

void Game::Rewind() {
  // The latest state at least kRewindSeconds before the collision (the earliest kept when
  // the flight is younger than that).
  const double target = trial_->t() - kRewindSeconds;
  while (checkpoints_.size() > 1 && checkpoints_.back()->state.t > target + 1e-9) checkpoints_.pop_back();
  const Checkpoint& c = *checkpoints_.back();
  trial_->Restore(c.state);
  inputs_.resize(c.inputs);
  safety_changes_.resize(c.safety_changes);
  track_.resize(c.track);
  next_track_t_ = c.next_track_t;
  debrief_ = c.debrief;
  next_checkpoint_t_ = trial_->t() + kCheckpointPeriod;
  voxels_.clear();  // refilled from the restored map
  recent_.clear();
  voxels_seen_ = 0;
  opt_.safety = trial_->method();
  prev_p_ = trial_->body().p_W;
  prev_q_ = trial_->body().q_WB;
  acc_ = 0;
  cue_watch_.Reset(*trial_);
  ++rewinds_;
  notice_ = Fmt("rewound to %.1f s: pause (Space/Start) flies on", trial_->t());
  notice_until_ = clock_ + 4.0;
  result_lines_.clear();
  Enter(Phase::kPaused);
}

void Game::MenuInput(const InputFrame& in) {
  for (Action a : in.actions) {
    int dir = 0;
    switch (a) {
      case Action::kMenuUp: menu_row_ = (menu_row_ + 4) % 5; break;
      case Action::kMenuDown: menu_row_ = (menu_row_ + 1) % 5; break;
      case Action::kMenuLeft: dir = -1; break;
      case Action::kMenuRight: dir = 1; break;
      case Action::kNext: dir = 1; menu_row_ = 0; break;
      case Action::kSafety: dir = 1; menu_row_ = 1; break;
      case Action::kCamera: NextCamera(); break;
      case Action::kConfirm: StartCountdown(); return;
      case Action::kCancel:
      case Action::kQuit: Enter(Phase::kQuit); return;
      default: break;
    }
    if (dir == 0) continue;
    if (menu_row_ == 0) {
      const int n = static_cast<int>(opt_.arenas.size());
      opt_.arena = (opt_.arena + dir + n) % n;
      LoadArena();
    } else if (menu_row_ == 1) {
      opt_.safety = NextMethod(opt_.safety, dir);
      UpdateBest();
    } else if (menu_row_ == 2) {
      opt_.max_speed = std::clamp(opt_.max_speed + 0.5 * dir, 0.5, 6.0);
    } else if (menu_row_ == 3) {
      const double d = std::clamp(opt_.forest_density + 0.25 * dir, 0.25, 2.0);
      if (d != opt_.forest_density && HasForestGenerator(world_)) {
        opt_.forest_density = d;
        LoadArena();
      }
    } else {
      if (dir > 0 || opt_.seed > 0) opt_.seed += dir;
      LoadArena();
    }
  }
}

void Game::FlightStep(const InputFrame& in, double frame_dt) {
  // The stick state of this frame holds for every step it covers.
  const StickCommand cmd = in.sticks_valid ? ScaleSticks(in.sticks, config_.vehicle.teleop, config_.vehicle.teleop.forward_speed)
                                           : StickCommand{};  // safe hover
  *sticks_ = cmd;
  input_source_ = in.source;
  acc_ += frame_dt;
  const double dt = trial_->dt();
  int n = 0;
  while (acc_ >= dt && !trial_->Done()) {
    if (n >= opt_.max_steps_per_frame) {  // cap the catch-up: the sim slows, it does not spiral
      acc_ = 0;
      break;
    }
    prev_p_ = trial_->body().p_W;
    prev_q_ = trial_->body().q_WB;
    trial_->Step();
    cue_watch_.AfterStep(*trial_, clock_ - (acc_ - dt), &cues_);  // the step's own game time
    inputs_.push_back(trial_->last_stick());
    debrief_.Observe(*trial_);
    recent_.push_back(Pose{trial_->t(), trial_->body().p_W, trial_->body().q_WB, trial_->rotors().angle});
    while (recent_.front().t < trial_->t() - kCollisionReplaySeconds - 1e-9) recent_.pop_front();
    KeepCheckpoint();
    acc_ -= dt;
    ++n;
    if (trial_->t() + 1e-9 >= next_track_t_) {
      track_.push_back(trial_->body().p_W);
      next_track_t_ += 0.1;
    }
  }
  last_steps_ = n;
  if (trial_->Done() && phase_ != Phase::kTutorial) EndFlight(false);  // the tutorial flies its own ending
}

void Game::Update(const InputFrame& in, double frame_dt) {
  clock_ += frame_dt;
  cues_.clear();
  last_steps_ = 0;
  input_message_ = in.message;
  if (in.Has(Action::kQuit)) {
    Quit();
    return;
  }
  for (Action a : in.actions) {  // in every phase
    if (a == Action::kLegend) legend_ = !legend_;
    if (a == Action::kMute) {
      muted_ = !muted_;
      notice_ = muted_ ? "sound off (M: on)" : "sound on (M: off)";
      notice_until_ = clock_ + 2.0;
    }
  }
  switch (phase_) {
    case Phase::kStart: MenuInput(in); break;
    case Phase::kCountdown: CountdownInput(in, frame_dt); break;
    case Phase::kFlight:
    case Phase::kPaused: FlightInput(in, frame_dt); break;
    case Phase::kResult:
      replay_clock_ += frame_dt;
      ResultInput(in);
      break;
    case Phase::kTutorial: TutorialInput(in, frame_dt); break;
    case Phase::kQuit: break;
  }
}

void Game::CountdownInput(const InputFrame& in, double frame_dt) {
  if (in.Has(Action::kCancel)) {
    Enter(Phase::kStart);
    return;
  }
  if (in.Has(Action::kCamera)) NextCamera();
  // A beep as each digit shows (3 at the start), a higher one at "go", each at the instant
  // within the frame that the countdown crosses it.
  const double before = countdown_left_, start = clock_ - frame_dt;
  countdown_left_ -= frame_dt;
  for (int k = static_cast<int>(std::ceil(before - 1e-9)) - 1; k >= 1; --k)  // the digit k shows from k + 1e-9 on
    if (before > k + 1e-9 && countdown_left_ <= k + 1e-9) cues_.push_back({Cue::kCountdown, start + before - k});
  if (countdown_left_ <= 1e-9) {
    cues_.push_back({Cue::kGo, std::max(start, start + before)});
    StartFlight();
  }
}

void Game::NextCamera() { rig_.set_mode(static_cast<render::CameraMode>((static_cast<int>(rig_.mode()) + 1) % render::kCameraModeCount)); }

void Game::FlightInput(const InputFrame& in, double frame_dt) {
  bool step = phase_ == Phase::kFlight;
  for (Action a : in.actions) {
    if (a == Action::kPause) {
      Enter(phase_ == Phase::kFlight ? Phase::kPaused : Phase::kFlight);
      step = false;  // resume on the next frame with a fresh accumulator
      acc_ = 0;
    } else if (a == Action::kCamera) {
      NextCamera();
    } else if (a == Action::kRestart) {
      EndFlight(true);
      StartCountdown();
      return;
    } else if (a == Action::kCancel) {
      EndFlight(true);
      return;
    } else if (a == Action::kSafety) {
      ToggleSafety();
    }
  }
  if (step) FlightStep(in, frame_dt);
}

void Game::ToggleSafety() {
  opt_.safety = NextMethod(opt_.safety, 1);
  // Now, in this flight (after a stop in progress has ended), and recorded so that the
  // replay toggles at the same step; the next flight starts with it too.
  trial_->RequestMethod(opt_.safety);
  const std::string name = MethodName(opt_.safety);
  safety_changes_.emplace_back(static_cast<long>(inputs_.size()), name);
  notice_ = trial_->method_pending() && trial_->supervisor().state() != safety::SupervisorState::kMonitoring
                ? "safety " + name + " when this stop ends"
                : "safety " + name + " now";
  notice_until_ = clock_ + 2.5;
}

std::string Game::TakeVideoRequest() {
  std::string r;
  r.swap(video_request_);
  return r;
}

void Game::ResultInput(const InputFrame& in) {
  for (Action a : in.actions) {
    if (a == Action::kSaveVideo) {
      if (last_session_.empty()) {
        video_status_ = "no video: this flight was not recorded";
      } else {
        video_request_ = last_session_;
        video_status_ = "saving the video: " + last_session_ + "/flight.mp4 ...";
      }
      continue;
    }
    if (a == Action::kRewind && CanRewind()) {
      Rewind();
      return;
    }
    if (a == Action::kConfirm || a == Action::kRestart) {
      StartCountdown();
      return;
    }
    if (a == Action::kNext) {
      opt_.arena = (opt_.arena + 1) % static_cast<int>(opt_.arenas.size());
      LoadArena();
      StartCountdown();
      return;
    }
    if (a == Action::kCancel) {
      trial_.reset();
      LoadArena();
      Enter(Phase::kStart);
      return;
    }
  }
}

std::vector<std::string> Game::FlightHud() const {
  std::vector<std::string> h;
  const Trial& t = *trial_;
  const double yaw = t.vehicle_state().yaw;
  const Eigen::Vector3d d = t.world().goal_W - t.body().p_W;
  const double bearing = std::atan2(d.y(), d.x());
  double rel = std::remainder(bearing - yaw, 2 * kPi) * 180.0 / kPi;  // + : goal to the left
  h.push_back(Fmt("heading %03.0f deg   goal %.1f m, bearing %03.0f deg (%.0f deg %s)", WrapDeg(yaw * 180 / kPi),
                  d.norm(), WrapDeg(bearing * 180 / kPi), std::abs(rel), rel >= 0 ? "left" : "right"));
  h.push_back(Fmt("elapsed %.1f s of %.0f s   max speed %.1f m/s   input %s", t.t(), t.config().max_time,
                  t.config().vehicle.teleop.forward_speed, input_source_.c_str()));
  if (t.method_pending()) h.push_back("safety " + std::string(MethodName(opt_.safety)) + " requested: it takes over when this stop ends");
  if (!input_message_.empty()) h.push_back("!!! " + input_message_);
  if (clock_ < notice_until_) h.push_back(notice_);
  if (phase_ == Phase::kPaused) h.push_back("PAUSED - Space/Start to resume, R restart, Esc end");
  return h;
}

void Game::CollisionReplay(render::FrameInput* in) {
  // The loop: the last kCollisionReplaySeconds, then a half-second pause on the hit.
  const double span = recent_.back().t - recent_.front().t;
  const double u = std::fmod(replay_clock_, span + 0.5);
  replay_t_ = recent_.front().t + std::min(u, span);
  auto it = std::lower_bound(recent_.begin(), recent_.end(), replay_t_,
                             [](const Pose& p, double t) { return p.t < t; });
  if (it == recent_.end()) it = std::prev(it);
  in->p_W = it->p_W;
  in->q_WB = it->q_WB;
  in->rotor_angle = it->rotor;
  in->t = it->t;
  in->diag = nullptr;  // the safety overlay is of the end, not of the replayed instant
  in->voxels_W = nullptr;  // nor the observed map: the true world and the vehicle, clearly
}

void Game::FillScreen(render::FrameInput* frame) {
  render::FrameInput& in = *frame;
  render::ScreenPanel& panel = in.panel;
  switch (phase_) {
    case Phase::kStart: {
      panel.title = "SKYSTOP";
      const double goal = (world_.goal_W - world_.start_W).norm();
      const std::string rows[5] = {
          "arena      " + world_.name + "  (" + opt_.arenas[opt_.arena] + ")",
          "safety     " + std::string(MethodName(opt_.safety)), Fmt("max speed  %.1f m/s", opt_.max_speed),
          HasForestGenerator(world_)
              ? Fmt("density    x%.2f  (%zu trunks)", opt_.forest_density, world_.obstacles.size())
              : std::string("density    -- (no forest in this arena)"),
          Fmt("seed       %llu", static_cast<unsigned long long>(opt_.seed))};
      panel.lines.push_back("fly to the goal; the safety net may stop you");
      panel.lines.push_back("");
      for (int i = 0; i < 5; ++i) panel.lines.push_back(std::string(i == menu_row_ ? "> " : "  ") + rows[i]);
      panel.lines.push_back("");
      panel.lines.push_back(Fmt("goal       %.0f m from the start", goal));
      panel.lines.push_back("your best  " + best_);
      panel.lines.push_back("");
      panel.lines.push_back("up/down (d-pad): choose   left/right: change   Enter/A: fly   Esc/B: quit");
      panel.lines.push_back("fly: W/S fwd  A/D side  arrows climb/yaw (Q/E)  Tab camera  Space pause  L legend  M mute");
      panel.lines.push_back("operator " + opt_.operator_name);
      if (clock_ < notice_until_ && !notice_.empty()) panel.lines.push_back(notice_);
      if (!input_message_.empty()) panel.lines.push_back("!!! " + input_message_);
      in.flight_hud = false;
      break;
    }
    case Phase::kCountdown:
      panel.title = Fmt("%d", std::max(1, static_cast<int>(std::ceil(countdown_left_ - 1e-9))));
      panel.title_scale = 6.0f;
      panel.lines.push_back("get ready: " + world_.name + ", safety " + MethodName(opt_.safety));
      in.flight_hud = false;
      break;
    case Phase::kResult:
      if (trial_ && trial_->Summary().collided && !recent_.empty()) CollisionReplay(&in);
      if (!result_lines_.empty()) {
        panel.title = result_lines_.front();
        const TrialSummary& s = trial_->Summary();
        panel.title_rgba = s.outcome == "success" ? Eigen::Vector4f(0.45f, 1.0f, 0.5f, 1)
                           : s.collided           ? Eigen::Vector4f(1.0f, 0.4f, 0.35f, 1)
                                                  : Eigen::Vector4f(1.0f, 0.8f, 0.3f, 1);
        panel.title_scale = 1.6f;
        panel.lines.assign(result_lines_.begin() + 1, result_lines_.end());
        if (!video_status_.empty()) panel.lines.push_back(video_status_);
        if (std::isfinite(replay_t_)) panel.anchor_x = 1.0f;  // the replay on the left
      }
      in.flight_hud = false;
      hud_.clear();
      break;
    case Phase::kTutorial:
      if (tut_step_ == TutorialStep::kWelcome) {
        const std::vector<std::string> text = TutorialText();
        panel.title = text.front();
        panel.lines.assign(text.begin() + 1, text.end());
        in.flight_hud = false;
      }
      break;
    default:
      break;
  }
}

void Game::BuildFrame(int width, int height, render::Scene* scene) {
  render::FrameInput in;
  hud_.clear();
  replay_t_ = std::numeric_limits<double>::quiet_NaN();
  if (trial_) {
    const Trial& t = *trial_;
    // Interpolate between the last two steps by the fraction of a step not yet simulated.
    const double alpha = phase_ == Phase::kFlight ? std::clamp(acc_ / t.dt(), 0.0, 1.0) : 1.0;
    in = app::TrialFrame(t, &guidance_cache_);
    in.p_W = prev_p_ + alpha * (t.body().p_W - prev_p_);
    in.q_WB = prev_q_.slerp(alpha, t.body().q_WB);
    const std::vector<Eigen::Vector3f>& occ = t.map().OccupiedCentres();
    for (; voxels_seen_ < occ.size(); ++voxels_seen_)
      if (occ[voxels_seen_].z() > 0.25f) voxels_.push_back(occ[voxels_seen_]);
    in.voxels_W = &voxels_;
    in.track_W = &track_;
    hud_ = FlightHud();
    if (phase_ == Phase::kTutorial) {
      const std::vector<std::string> text = TutorialText();
      hud_.insert(hud_.begin(), text.begin(), text.end());
    }
  } else {
    in = render::StartPose(phase_ == Phase::kTutorial ? tut_world_ : world_);
  }
  FillScreen(&in);
  const render::ScreenPanel& panel = in.panel;
  hud_.insert(hud_.end(), panel.lines.begin(), panel.lines.end());
  if (!panel.title.empty()) hud_.insert(hud_.begin(), panel.title);
  render::SceneOptions so;
  so.width = width;
  so.height = height;
  const float aspect = static_cast<float>(width) / static_cast<float>(std::max(1, height));
  const render::Camera cam =
      std::isfinite(replay_t_)
          ? render::CollisionCamera(trial_->world(), in.collision_W, recent_.front().p_W, aspect, 0.3f)
          : rig_.Update(in, aspect);
  in.hud_lines = hud_;
  in.legend = legend_;
  render::BuildScene(in, cam, so, scene);
  screen_.clear();
  for (const render::Text& t : scene->texts) screen_.push_back(t.text);
}

}  // namespace skystop::game
