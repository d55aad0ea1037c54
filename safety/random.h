#pragma once
// The one family of random numbers, for the engine and the safety module alike (it lives in
// the lowest layer, which links nothing): deterministic and portable, the same seed gives
// the same stream on every platform and standard library (std::*_distribution does not
// promise that). SplitMix64 mixes seeds and drives SplitMixRng (the escape sampler's small
// stream); Rng is xoshiro256** seeded through it, with uniform and normal draws.

#include <cmath>
#include <cstdint>

namespace skystop {

/// splitmix64 step: a good 64-bit mixer for deriving seeds.
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Combines a base seed with another (a trial seed, a stream id) into a new seed.
inline uint64_t MixSeed(uint64_t a, uint64_t b) { return SplitMix64(a ^ SplitMix64(b + 0x51ED)); }

/// The SplitMix64 sequence itself as a stream: draw k is SplitMix64(seed + k * golden).
class SplitMixRng {
 public:
  explicit SplitMixRng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    const uint64_t x = SplitMix64(state_);
    state_ += 0x9E3779B97F4A7C15ull;
    return x;
  }
  /// Uniform integer in [0, n), n > 0 (rejection sampling: unbiased).
  uint64_t Below(uint64_t n) {
    const uint64_t limit = ~uint64_t{0} - (~uint64_t{0} % n);  // a multiple of n
    uint64_t x;
    do {
      x = Next();
    } while (x >= limit);
    return x % n;
  }

 private:
  uint64_t state_;
};

/// xoshiro256** generator with uniform and normal draws.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (auto& w : s_) w = x = SplitMix64(x);
  }
  uint64_t Next() {
    const uint64_t r = Rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return r;
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal (Box-Muller, no cached second value: simple and reproducible).
  double Normal() {
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace skystop
