#pragma once
// The game's sound: short cues synthesised in code (no sample files) for what the trainee
// must notice: the countdown, the safety net taking over (stop), a push it refuses while
// holding, control handed back, and a collision.
//
// Time: the sound track runs on the game clock (the sum of the frames' durations, exactly
// 1/60 s a frame under a script), one sample every 1/kSampleRate s of it: a cue that happens
// at game time t starts at sample round(t * kSampleRate). The game stamps each cue with the
// time of the physics step it happened in (Game::cues()), and after every frame the caller
// feeds the track up to the frame's end (AudioOut::Feed). Nothing here reads the wall clock
// or touches the flight: the sim computes the same with or without sound.

#include "engine/trial.h"

#include <SDL_audio.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

namespace skystop::game {

constexpr int kSampleRate = 48000;  ///< Hz, mono, signed 16-bit

/// The cues.
enum class Cue { kCountdown, kGo, kStop, kRefusal, kHandBack, kCollision };
/// "countdown" | "go" | "stop" | "refusal" | "hand-back" | "collision".
const char* CueName(Cue c);
/// A cue's length (s).
double CueSeconds(Cue c);

/// A cue and the game time it starts at (s).
struct CueEvent {
  Cue cue;
  double t;
};

/// Watches a flight step by step for the moments that have a cue: a stop issued, a refused
/// push (the start of a refused episode), control handed back, the collision.
class CueWatch {
 public:
  /// A new flight (or one restored to another state).
  void Reset(const Trial& trial);
  /// After a step of `trial`; game_t is the game time of that step.
  void AfterStep(const Trial& trial, double game_t, std::vector<CueEvent>* out);

 private:
  int stops_ = 0;
  bool collided_ = false;
  safety::Phase phase_ = safety::Phase::kFree;
};

/// The synthesiser: the sound of game time [0, t) from the cues, in order, sample by sample.
/// Deterministic: the same cues and feeds give the same samples.
class SoundTrack {
 public:
  /// Appends to *out the samples of [end(), until_t) with the cues given (each starts at its
  /// time, or at the start of this span if it is earlier); muted: silence (cues dropped).
  void Render(const std::vector<CueEvent>& cues, double until_t, bool muted, std::vector<int16_t>* out);
  /// Samples rendered so far.
  int64_t samples() const { return n_; }

 private:
  struct Voice {
    Cue cue;
    int64_t start;  ///< sample
  };
  std::vector<Voice> voices_;
  int64_t n_ = 0;
};

/// The sound of the cue c, `i` samples after its onset (in [-1, 1]; 0 after its end).
float CueSample(Cue c, int64_t i);

/// The output device (SDL audio, 48 kHz mono S16). Live: frames take wall time; the device
/// plays the track with a short lead, a late frame costs a moment of silence, and a lead
/// that grows (the clock of the card runs slower) is trimmed. Timeline (a script, the
/// benchmark): frames are computed faster than they play; the device plays every sample of
/// the track in order, waiting for the game rather than filling in silence, so that a file
/// written by SDL's disk driver holds the track sample for sample (after the whole buffers
/// of silence SDL plays while the device opens paused). The game never waits for the device.
class AudioOut {
 public:
  enum class Pacing { kLive, kTimeline };
  /// Opens the default output device. Without one (or with SDL_AUDIODRIVER naming none that
  /// works) the game plays silently: *note says so, once, and Feed does nothing.
  AudioOut(Pacing pacing, std::string* note);
  /// Timeline: lets the device play what is queued (at most 2 s of wall time), then closes.
  ~AudioOut();
  AudioOut(const AudioOut&) = delete;
  AudioOut& operator=(const AudioOut&) = delete;

  bool open() const { return device_ != 0; }
  /// The track up to game time until_t, with the cues since the last call.
  void Feed(const std::vector<CueEvent>& cues, double until_t, bool muted);
  /// Samples the device has been given to play (for tests).
  int64_t fed() const { return track_.samples(); }

 private:
  static void Callback(void* self, Uint8* stream, int len);
  void Fill(int16_t* out, int n);

  Pacing pacing_;
  SDL_AudioDeviceID device_ = 0;
  int buffer_ = 0;  ///< samples per device buffer
  SoundTrack track_;
  std::vector<int16_t> scratch_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<int16_t> queue_;  ///< rendered, not yet played
  bool closing_ = false;
  bool flush_ = false;    ///< closing (timeline): hand over the tail without waiting
  bool drained_ = false;  ///< the device has taken every sample fed
};

}  // namespace skystop::game
