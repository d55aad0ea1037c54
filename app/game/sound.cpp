#include "app/game/sound.h"

#include <SDL.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace skystop::game {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAttack = 0.002, kRelease = 0.02;  // s
constexpr size_t kLiveLead = kSampleRate / 25;      // 40 ms queued ahead in live play
constexpr size_t kLiveMaxLead = kSampleRate / 6;    // a lead beyond 170 ms is trimmed

double Tone(double hz, double t) { return std::sin(2 * kPi * hz * t); }
/// A tone with its third and fifth harmonics: reads as an alarm, not a sine.
double Buzz(double hz, double t) { return 0.7 * Tone(hz, t) + 0.2 * Tone(3 * hz, t) + 0.1 * Tone(5 * hz, t); }

/// Reproducible white noise in [-1, 1] from the sample index (an integer hash).
double Noise(int64_t i) {
  uint64_t x = static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull;
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  return static_cast<double>(x >> 11) / static_cast<double>(1ull << 52) - 1.0;
}

/// Holds stderr on /dev/null while it lives: the audio libraries under SDL (ALSA's default
/// error handler) print a screenful when there is no sound card; the one note is ours.
class QuietStderr {
 public:
  QuietStderr() : saved_(dup(STDERR_FILENO)) {
    const int null = open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) dup2(null, STDERR_FILENO);
    if (null >= 0) close(null);
  }
  ~QuietStderr() {
    if (saved_ < 0) return;
    dup2(saved_, STDERR_FILENO);
    close(saved_);
  }

 private:
  int saved_;
};

}  // namespace

const char* CueName(Cue c) {
  switch (c) {
    case Cue::kCountdown: return "countdown";
    case Cue::kGo: return "go";
    case Cue::kStop: return "stop";
    case Cue::kRefusal: return "refusal";
    case Cue::kHandBack: return "hand-back";
    case Cue::kCollision: return "collision";
  }
  return "?";
}

double CueSeconds(Cue c) {
  switch (c) {
    case Cue::kCountdown: return 0.12;
    case Cue::kGo: return 0.30;
    case Cue::kStop: return 0.36;
    case Cue::kRefusal: return 0.22;
    case Cue::kHandBack: return 0.30;
    case Cue::kCollision: return 0.45;
  }
  return 0;
}

float CueSample(Cue c, int64_t i) {
  const double t = static_cast<double>(i) / kSampleRate, len = CueSeconds(c);
  if (i < 0 || t >= len) return 0.0f;
  // A short linear attack and release: no click at either end.
  const double env = std::min({1.0, t / kAttack, (len - t) / kRelease});
  double s = 0;
  switch (c) {
    case Cue::kCountdown: s = 0.45 * Tone(880, t); break;                       // beep
    case Cue::kGo: s = 0.5 * Tone(1320, t); break;                              // higher, longer
    case Cue::kStop: s = 0.6 * Buzz(t < 0.15 ? 988 : 659, t); break;           // falling two-tone alarm
    case Cue::kRefusal: s = 0.5 * Buzz(185, t) * (t < 0.09 || t > 0.13 ? 1 : 0.15); break;  // low double buzz
    case Cue::kHandBack: s = 0.4 * Tone(t < 0.12 ? 523.25 : 783.99, t); break;  // rising chime
    case Cue::kCollision:                                                        // a crash: noise and a thump
      s = 0.55 * Noise(i) * std::exp(-t / 0.08) + 0.45 * Tone(70, t) * std::exp(-t / 0.15);
      break;
  }
  return static_cast<float>(env * s);
}

void CueWatch::Reset(const Trial& trial) {
  stops_ = static_cast<int>(trial.Summary().stops.size());
  collided_ = trial.Summary().collided;
  phase_ = trial.supervisor().phase();
}

void CueWatch::AfterStep(const Trial& trial, double game_t, std::vector<CueEvent>* out) {
  const TrialSummary& s = trial.Summary();
  if (static_cast<int>(s.stops.size()) > stops_) out->push_back({Cue::kStop, game_t});
  const safety::Phase p = trial.supervisor().phase();
  if (p == safety::Phase::kRefused && phase_ != safety::Phase::kRefused) out->push_back({Cue::kRefusal, game_t});
  if (p == safety::Phase::kHandBack && phase_ != safety::Phase::kHandBack) out->push_back({Cue::kHandBack, game_t});
  if (s.collided && !collided_) out->push_back({Cue::kCollision, game_t});
  stops_ = static_cast<int>(s.stops.size());
  collided_ = s.collided;
  phase_ = p;
}

void SoundTrack::Render(const std::vector<CueEvent>& cues, double until_t, bool muted, std::vector<int16_t>* out) {
  const int64_t end = std::llround(until_t * kSampleRate);
  if (muted) voices_.clear();  // muting cuts what sounds
  else
    for (const CueEvent& e : cues) voices_.push_back({e.cue, std::max(n_, static_cast<int64_t>(std::llround(e.t * kSampleRate)))});
  if (end <= n_) return;
  out->reserve(out->size() + static_cast<size_t>(end - n_));
  for (int64_t i = n_; i < end; ++i) {
    float s = 0;
    for (const Voice& v : voices_) s += CueSample(v.cue, i - v.start);
    out->push_back(static_cast<int16_t>(std::lround(32767.0f * std::clamp(0.8f * s, -1.0f, 1.0f))));
  }
  n_ = end;
  voices_.erase(std::remove_if(voices_.begin(), voices_.end(),
                               [&](const Voice& v) {
                                 return v.start + std::llround(CueSeconds(v.cue) * kSampleRate) <= end;
                               }),
                voices_.end());
}

AudioOut::AudioOut(Pacing pacing, std::string* note) : pacing_(pacing) {
  const QuietStderr quiet;
  if (SDL_InitSubSystem(SDL_INIT_AUDIO) != 0) {
    *note = std::string("no sound (SDL audio: ") + SDL_GetError() + "): playing silently";
    return;
  }
  SDL_AudioSpec want{}, have{};
  want.freq = kSampleRate;
  want.format = AUDIO_S16SYS;
  want.channels = 1;
  want.samples = 512;
  want.callback = &AudioOut::Callback;
  want.userdata = this;
  device_ = SDL_OpenAudioDevice(nullptr, 0, &want, &have, 0);  // 0: SDL converts to the device
  if (device_ == 0) {
    *note = std::string("no sound (no audio device: ") + SDL_GetError() + "): playing silently";
    SDL_QuitSubSystem(SDL_INIT_AUDIO);
    return;
  }
  buffer_ = have.samples;
  if (pacing_ == Pacing::kLive) queue_.assign(kLiveLead, 0);
  SDL_PauseAudioDevice(device_, 0);  // the only pause call: the callback may wait (timeline)
}

AudioOut::~AudioOut() {
  if (device_ == 0) return;
  {
    std::unique_lock<std::mutex> lk(mu_);
    if (pacing_ == Pacing::kTimeline) {
      // Play out the track: the callback hands over the tail (padded), and its next call,
      // finding nothing left, comes after the device has taken that tail.
      flush_ = true;
      cv_.notify_all();
      cv_.wait_for(lk, std::chrono::seconds(2), [&] { return drained_; });
    }
    closing_ = true;
  }
  cv_.notify_all();
  SDL_CloseAudioDevice(device_);
  SDL_QuitSubSystem(SDL_INIT_AUDIO);
}

void AudioOut::Feed(const std::vector<CueEvent>& cues, double until_t, bool muted) {
  if (device_ == 0) return;
  scratch_.clear();
  track_.Render(cues, until_t, muted, &scratch_);
  {
    std::lock_guard<std::mutex> lk(mu_);
    queue_.insert(queue_.end(), scratch_.begin(), scratch_.end());
    if (pacing_ == Pacing::kLive && queue_.size() > kLiveMaxLead)
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(queue_.size() - kLiveLead));
  }
  cv_.notify_all();
}

void AudioOut::Callback(void* self, Uint8* stream, int len) {
  static_cast<AudioOut*>(self)->Fill(reinterpret_cast<int16_t*>(stream), len / static_cast<int>(sizeof(int16_t)));
}

void AudioOut::Fill(int16_t* out, int n) {
  std::unique_lock<std::mutex> lk(mu_);
  const size_t want = static_cast<size_t>(n);
  if (pacing_ == Pacing::kTimeline)
    cv_.wait(lk, [&] { return closing_ || flush_ || queue_.size() >= want; });
  if (flush_ && queue_.empty()) drained_ = true;
  const size_t k = std::min(want, queue_.size());
  std::copy(queue_.begin(), queue_.begin() + static_cast<long>(k), out);
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(k));
  std::fill(out + k, out + n, int16_t{0});
  lk.unlock();
  cv_.notify_all();
}

}  // namespace skystop::game
