// The game's sound: the synthesised cues sit at their sample and nowhere else; the game
// marks the stop, a refused push, the hand-back and the collision at the game time of the
// step they happen in; through SDL's disk audio driver (the file holds the raw samples at the
// opened spec, 48 kHz mono S16) a scripted flight's countdown beeps and its stop cue are in
// the file at the times the game clock and the trial's stop record give; --mute and the M key
// silence it; with no audio device play runs silently with one note; and the flight computes
// the same with sound as without.
#include "app/game/game.h"
#include "app/game/sound.h"
#include "app/game/session.h"
#include "tests/app/cli_util.h"

#include <SDL.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <fstream>

namespace skystop::game {
namespace {

using skystop_test::Result;
using skystop_test::RunSkystop;
using skystop_test::Slurp;
using skystop_test::TempDir;

constexpr double kFrame = 1.0 / 60;
constexpr int kLoud = 300;  // |sample| above this is sound (a cue peaks near 0.8 * 0.45 * 32767 > 10000)

std::vector<int16_t> ReadS16(const std::string& file) {
  const std::string raw = Slurp(file);
  std::vector<int16_t> s(raw.size() / 2);
  std::memcpy(s.data(), raw.data(), 2 * s.size());
  return s;
}

// Onsets (s): the first loud sample after at least 20 ms without one.
std::vector<double> Onsets(const std::vector<int16_t>& s) {
  std::vector<double> out;
  long quiet = kSampleRate;  // the start counts as after silence
  for (size_t i = 0; i < s.size(); ++i) {
    if (std::abs(s[i]) > kLoud) {
      if (quiet >= kSampleRate / 50) out.push_back(static_cast<double>(i) / kSampleRate);
      quiet = 0;
    } else {
      ++quiet;
    }
  }
  return out;
}

// SDL plays silence while a device is paused (it opens paused): the disk driver may write a
// few whole buffers of it before the track begins. The track's offset in the file from the
// first onset and where that cue must be: it is a whole number of 512-sample buffers.
double Preroll(double first_onset, double first_cue_t) {
  const double off = first_onset - first_cue_t, buffer = 512.0 / kSampleRate;
  EXPECT_GT(off, -0.003) << "the track starts early";
  EXPECT_NEAR(off, buffer * std::round(off / buffer), 0.003) << "not a whole number of device buffers";
  return buffer * std::round(off / buffer);
}

// Power of s[from, from + n) at hz (Goertzel), normalised by n.
double Power(const std::vector<int16_t>& s, size_t from, size_t n, double hz) {
  const double w = 2 * M_PI * hz / kSampleRate;
  double re = 0, im = 0;
  for (size_t i = 0; i < n && from + i < s.size(); ++i) {
    re += s[from + i] * std::cos(w * static_cast<double>(i));
    im += s[from + i] * std::sin(w * static_cast<double>(i));
  }
  return (re * re + im * im) / static_cast<double>(n);
}

TEST(Sound, EachCueStartsAtItsSampleAndMutingSilencesIt) {
  for (Cue c : {Cue::kCountdown, Cue::kGo, Cue::kStop, Cue::kRefusal, Cue::kHandBack, Cue::kCollision}) {
    SoundTrack track;
    std::vector<int16_t> s;
    // Frames of 1/60 s; the cue at 0.5003 s, within the 31st frame.
    for (int f = 1; f <= 60; ++f) {
      std::vector<CueEvent> cues;
      if (f == 31) cues.push_back({c, 0.5003});
      track.Render(cues, f * kFrame, false, &s);
    }
    ASSERT_EQ(s.size(), static_cast<size_t>(kSampleRate)) << CueName(c);
    const std::vector<double> on = Onsets(s);
    ASSERT_GE(on.size(), 1u) << CueName(c);
    EXPECT_NEAR(on[0], 0.5003, 0.0015) << CueName(c);  // within its 2 ms attack
    size_t last = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (std::abs(s[i]) > kLoud) last = i;
    EXPECT_NEAR(static_cast<double>(last) / kSampleRate, 0.5003 + CueSeconds(c), 0.025) << CueName(c);
    // The same feeds give the same samples; muted, none.
    SoundTrack again, muted;
    std::vector<int16_t> s2, m;
    for (int f = 1; f <= 60; ++f) {
      std::vector<CueEvent> cues;
      if (f == 31) cues.push_back({c, 0.5003});
      again.Render(cues, f * kFrame, false, &s2);
      muted.Render(cues, f * kFrame, true, &m);
    }
    EXPECT_EQ(s, s2);
    ASSERT_EQ(m.size(), s.size());
    EXPECT_TRUE(std::all_of(m.begin(), m.end(), [](int16_t v) { return v == 0; })) << CueName(c);
  }
  // The cues sound different: the stop's alarm opens at 988 Hz, the countdown beep at 880.
  auto one = [](Cue c) {
    SoundTrack t;
    std::vector<int16_t> s;
    t.Render({{c, 0.0}}, 0.5, false, &s);
    return s;
  };
  const std::vector<int16_t> stop = one(Cue::kStop), beep = one(Cue::kCountdown);
  EXPECT_GT(Power(stop, 0, 4800, 988), 20 * Power(stop, 0, 4800, 880));
  EXPECT_GT(Power(beep, 0, 4800, 880), 20 * Power(beep, 0, 4800, 988));
}

GameOptions Warehouse(safety::Method safety, double countdown) {
  GameOptions go;
  go.countdown = countdown;
  go.max_time = 40;
  go.arena = 1;  // warehouse: a wall 2.7 m to the right of the start
  go.safety = safety;
  return go;
}

Sticks Side(double left) {
  Sticks s{};
  s[Axis::kLeft] = left;
  return s;
}

// A flight from the start screen; the cues it made, and the game clock at "go".
struct Flown {
  std::vector<CueEvent> cues;
  double go_clock = -1;
};

// Runs frames (calling feed after each) with the sticks of `sticks(frame)` until done().
template <class SticksAt, class Done, class Feed>
void Fly(Game* g, Flown* f, SticksAt sticks, Done done, Feed feed, int max_frames = 60 * 30) {
  for (int i = 0; i < max_frames && g->phase() != Phase::kQuit; ++i) {
    InputFrame in{sticks(i), true, {}, "script", ""};
    if (i == 0) in.actions.push_back(Action::kConfirm);
    const Phase before = g->phase();
    g->Update(in, kFrame);
    feed(*g);
    if (before != Phase::kFlight && g->phase() == Phase::kFlight) f->go_clock = g->clock();
    f->cues.insert(f->cues.end(), g->cues().begin(), g->cues().end());
    if (done()) return;
  }
}

std::vector<Cue> Kinds(const std::vector<CueEvent>& e) {
  std::vector<Cue> k;
  for (const CueEvent& c : e) k.push_back(c.cue);
  return k;
}

TEST(Sound, TheGameMarksStopRefusalHandBackAndCollisionAtTheirStep) {
  // Into the wall at full stick and keep pushing through the stop, let go, push into it
  // again (refused), then away (control returned): the guidance test's sequence.
  Game g(Warehouse(safety::Method::kOn, 0));
  Flown f;
  const auto nothing = [](const Game&) {};
  const auto sup = [&] { return g.trial() ? g.trial()->supervisor().phase() : safety::Phase::kFree; };
  int stage = 0, stage_frames = 0;
  auto sticks = [&](int) {
    ++stage_frames;
    switch (stage) {
      case 0: if (stage_frames > 60) stage = 1, stage_frames = 0; return Sticks{};  // hover: the map is built
      case 1: if (sup() == safety::Phase::kAwaitNeutral) stage = 2, stage_frames = 0; return Side(-1);
      case 2: if (stage_frames > 30) stage = 3, stage_frames = 0; return Sticks{};
      case 3: if (sup() == safety::Phase::kRefused) stage = 4, stage_frames = 0; return Side(-1);
      default: return Side(1);
    }
  };
  Fly(&g, &f, sticks, [&] { return stage == 4 && stage_frames > 90; }, nothing);
  ASSERT_NE(g.trial(), nullptr);
  const TrialSummary& s = g.trial()->Summary();
  ASSERT_EQ(s.stops.size(), 1u);
  const std::vector<Cue> want = {Cue::kGo, Cue::kStop, Cue::kRefusal, Cue::kHandBack};
  EXPECT_EQ(Kinds(f.cues), want);
  ASSERT_EQ(f.cues.size(), 4u);
  // Each at the game time of its step: the flight's sim time 0 is the clock at "go".
  const double dt = g.trial()->dt();
  EXPECT_NEAR(f.cues[1].t, f.go_clock + s.stops[0].record.t + dt, 1e-6);  // the step after the one at record.t
  ASSERT_TRUE(std::isfinite(s.stops[0].cost.handback_t));
  EXPECT_NEAR(f.cues[3].t, f.go_clock + s.stops[0].cost.handback_t, dt + 1e-6);
  EXPECT_LT(f.cues[2].t, f.cues[3].t);

  // Safety off, into the wall: the collision, at its time.
  Game off(Warehouse(safety::Method::kOff, 0));
  Flown c;
  Fly(&off, &c, [](int i) { return i < 30 ? Sticks{} : Side(-1); }, [&] { return off.phase() == Phase::kResult; },
      nothing);
  ASSERT_TRUE(off.trial()->Summary().collided);
  const std::vector<Cue> crash = {Cue::kGo, Cue::kCollision};
  EXPECT_EQ(Kinds(c.cues), crash);
  EXPECT_NEAR(c.cues.back().t, c.go_clock + off.trial()->Summary().collision.t, off.trial()->dt() + 1e-6);
}

class DiskAudio : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_.path() + "/sound.raw";
    ::setenv("SDL_AUDIODRIVER", "disk", 1);
    ::setenv("SDL_DISKAUDIOFILE", file_.c_str(), 1);
    ::setenv("SDL_DISKAUDIODELAY", "0", 1);  // the driver takes buffers as fast as they come
  }
  void TearDown() override {
    ::unsetenv("SDL_AUDIODRIVER");
    ::unsetenv("SDL_DISKAUDIOFILE");
    ::unsetenv("SDL_DISKAUDIODELAY");
  }
  TempDir dir_;
  std::string file_;
};

TEST_F(DiskAudio, TheCountdownAndTheStopAreInTheFileAtTheirTimes) {
  // The countdown (3 s), then full stick at the wall until the stop, and 0.4 s on.
  Game g(Warehouse(safety::Method::kOn, 3.0));
  Flown f;
  int after_stop = -1;
  {
    std::string note;
    AudioOut audio(AudioOut::Pacing::kTimeline, &note);
    if (!audio.open()) GTEST_SKIP() << note;
    Fly(&g, &f, [&](int i) { return i < 60 * 4 ? Sticks{} : Side(-1); },
        [&] {
          if (after_stop < 0 && g.trial() && !g.trial()->Summary().stops.empty()) after_stop = 0;
          return after_stop >= 0 && ++after_stop > 24;
        },
        [&](const Game& game) { audio.Feed(game.cues(), game.clock(), game.muted()); });
    EXPECT_EQ(audio.fed(), std::llround(g.clock() * kSampleRate));
  }  // the device plays out the track and closes: the file is complete
  ASSERT_NE(g.trial(), nullptr);
  const TrialSummary& s = g.trial()->Summary();
  ASSERT_EQ(s.stops.size(), 1u);
  const std::vector<int16_t> samples = ReadS16(file_);
  // Every sample fed, in order (the driver pads its last buffer with silence).
  ASSERT_GE(samples.size(), static_cast<size_t>(std::llround(g.clock() * kSampleRate)));
  const std::vector<double> on = Onsets(samples);
  for (double t : on) std::printf("onset %.4f s\n", t);
  ASSERT_EQ(on.size(), 5u) << "3 beeps, go, stop";
  // The countdown started at the end of the first frame (Enter on the start screen): its
  // beeps are 1 s apart and "go" 3 s after the first; in the file, after SDL's pre-roll.
  const double pre = Preroll(on[0], kFrame), c0 = kFrame + pre;
  // Tolerance: the onset detector fires on the first sample above kLoud, within the cue's
  // 2 ms attack; a cue is placed at its instant within the frame (no frame quantisation),
  // so 3 ms covers it.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(on[k], c0 + k, 0.003) << "beep " << k;
  EXPECT_NEAR(on[3], c0 + 3.0, 0.003) << "go";
  // The flight starts in the frame of "go" (the game's clock, placed in the file after the
  // pre-roll, which is whole buffers of silence: 0 or 1 on an idle machine, more under load).
  EXPECT_NEAR(pre + f.go_clock, c0 + 3.0, kFrame + 1e-9);
  // The stop: at the game clock of "go" plus the stop's sim time (its record is stamped at the
  // start of the step that issued it; the cue at the step's end, dt later). Tolerance: one
  // physics step plus the onset detector's 3 ms.
  const double want = pre + f.go_clock + s.stops[0].record.t;
  EXPECT_NEAR(on[4], want, g.trial()->dt() + 0.003) << "stop at sim " << s.stops[0].record.t;
  // And it is the stop's alarm (988 Hz), not another cue.
  const size_t at = static_cast<size_t>(on[4] * kSampleRate) + 100;
  EXPECT_GT(Power(samples, at, 4000, 988), 20 * Power(samples, at, 4000, 880));

  // The flight computed the same as without sound: same inputs, same summary.
  Game quiet(Warehouse(safety::Method::kOn, 3.0));
  Flown q;
  int q_after = -1;
  Fly(&quiet, &q, [&](int i) { return i < 60 * 4 ? Sticks{} : Side(-1); },
      [&] {
        if (q_after < 0 && quiet.trial() && !quiet.trial()->Summary().stops.empty()) q_after = 0;
        return q_after >= 0 && ++q_after > 24;
      },
      [](const Game&) {});
  EXPECT_EQ(SummaryJson(quiet.trial()->Summary(), 2), SummaryJson(s, 2));
}

// `skystop play` with the disk driver: a 2 s script (Enter at 0.2 s, the countdown's beeps
// at 13/60 and 1 + 13/60 s of the game clock); --mute writes a silent file of the same length; the M key mutes at once.
TEST_F(DiskAudio, PlayMuteFlagAndKeySilenceTheTrackAndNoDeviceIsOneNote) {
  const std::string script = dir_.Write("s.csv", "t,input,value\n0.2,confirm,1\n2.0,quit,1\n");
  const std::string env_file = "SDL_DISKAUDIOFILE=" + file_;
  const std::vector<std::string> env = {"SDL_VIDEODRIVER=offscreen", "SDL_AUDIODRIVER=disk", env_file,
                                        "SDL_DISKAUDIODELAY=0"};
  const std::vector<std::string> args = {"play", "--script", script, "--no-record", "--size", "160x90"};
  Result r = RunSkystop(args, env);
  if (r.err.find("no SDL GL window") != std::string::npos || r.err.find("no display") != std::string::npos)
    GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("no sound"), std::string::npos) << r.err;
  const std::vector<int16_t> loud = ReadS16(file_);
  const std::vector<double> on = Onsets(loud);
  ASSERT_GE(on.size(), 2u);
  // The script's frame at 0.2 s ends at 13/60 s (frames end at k/60; the first frame whose
  // start reaches 0.2 s is the 13th).
  const double pre = Preroll(on[0], 13 * kFrame);
  EXPECT_NEAR(on[1], pre + 13 * kFrame + 1.0, 0.003);

  std::vector<std::string> muted = args;
  muted.push_back("--mute");
  r = RunSkystop(muted, env);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<int16_t> silent = ReadS16(file_);
  EXPECT_GE(silent.size(), static_cast<size_t>(1.9 * kSampleRate));
  EXPECT_TRUE(std::all_of(silent.begin(), silent.end(), [](int16_t v) { return v == 0; }));

  // M at 0.8 s: the first beep sounds, the second (1.2 s) does not.
  const std::string key = dir_.Write("m.csv", "t,input,value\n0.2,confirm,1\n0.8,mute,1\n2.0,quit,1\n");
  r = RunSkystop({"play", "--script", key, "--no-record", "--size", "160x90"}, env);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> keyed = Onsets(ReadS16(file_));
  ASSERT_EQ(keyed.size(), 1u);
  Preroll(keyed[0], 13 * kFrame);

  // No audio device: the game runs, silently, and says so once.
  r = RunSkystop(args, {"SDL_VIDEODRIVER=offscreen", "SDL_AUDIODRIVER=nosuchdriver"});
  ASSERT_EQ(r.code, 0) << r.err;
  size_t notes = 0;
  for (size_t at = r.err.find("no sound"); at != std::string::npos; at = r.err.find("no sound", at + 1)) ++notes;
  EXPECT_EQ(notes, 1u) << r.err;
  EXPECT_EQ(skystop_test::Lines(r.err), 2) << r.err;  // the renderer's line and the note
  EXPECT_NE(r.err.find("playing silently"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace skystop::game
