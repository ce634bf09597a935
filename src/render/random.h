#pragma once
// Seeded pseudo-random numbers for the renderer: the same seed gives the same stream on every
// architecture (integer arithmetic, and a Gaussian sampler built on det_math).
//
// Value types; reentrant; an instance is thread-bound to whoever owns it.
#include <array>
#include <bit>
#include <cstdint>

namespace deckhand::render {

// SplitMix64 (Steele, Lea, Flood 2014): seeds the main generator and hashes lattice points.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

// Stateless 64-bit mix of a key (one SplitMix64 step): lattice hashing for textures.
constexpr std::uint64_t mix64(std::uint64_t key) noexcept {
  std::uint64_t z = key + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// xoshiro256** 1.0 (Blackman, Vigna 2018).
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) noexcept { reseed(seed); }
  void reseed(std::uint64_t seed) noexcept {
    SplitMix64 sm(seed);
    for (auto& s : s_) {
      s = sm.next();
    }
  }
  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

// Standard normal samples by the ziggurat method (Marsaglia & Tsang 2000, 256 layers): exact
// distribution (rejection in the wedges, Marsaglia's method in the tail), about one 32-bit
// draw per sample. The tables are built once with det_math, so the stream is the same
// everywhere. Thread-bound (owns its generator).
class GaussianSampler {
 public:
  explicit GaussianSampler(std::uint64_t seed) noexcept;
  void reseed(std::uint64_t seed) noexcept {
    rng_.reseed(seed);
    have_spare_ = false;
  }
  // One N(0, 1) sample. The fast path (~99 % of draws) is inline: one half of a 64-bit draw,
  // a table lookup and a compare.
  double next() noexcept {
    std::uint32_t bits = 0;
    if (have_spare_) {
      bits = spare_;
      have_spare_ = false;
    } else {
      const std::uint64_t r = rng_.next();
      bits = static_cast<std::uint32_t>(r);
      spare_ = static_cast<std::uint32_t>(r >> 32);
      have_spare_ = true;
    }
    return from_bits(bits);
  }
  // n samples into out, the same stream as n calls of next() (rounded to float), without the
  // per-sample bookkeeping: one 64-bit draw per two samples.
  void fill(float* out, std::size_t n) noexcept {
    std::size_t k = 0;
    if (have_spare_ && n > 0) {
      have_spare_ = false;
      out[k++] = static_cast<float>(from_bits(spare_));
    }
    for (; k + 1 < n; k += 2) {
      const std::uint64_t r = rng_.next();
      out[k] = static_cast<float>(from_bits(static_cast<std::uint32_t>(r)));
      out[k + 1] = static_cast<float>(from_bits(static_cast<std::uint32_t>(r >> 32)));
    }
    if (k < n) {
      const std::uint64_t r = rng_.next();
      out[k] = static_cast<float>(from_bits(static_cast<std::uint32_t>(r)));
      spare_ = static_cast<std::uint32_t>(r >> 32);
      have_spare_ = true;
    }
  }
  Xoshiro256& rng() noexcept { return rng_; }

 private:
  static const double* layer_edges() noexcept;  // 257 entries, built once (random.cpp)
  const double* kX = layer_edges();
  double slow_path(int layer, double x, bool negative) noexcept;
  double from_bits(std::uint32_t bits) noexcept {
    const int layer = static_cast<int>(bits & 0xffu);
    const bool negative = (bits & 0x100u) != 0;
    const double x = static_cast<double>(bits >> 9) * 0x1.0p-23 * kX[layer];
    if (x < kX[layer + 1]) {
      // The sign is a coin flip, so `negative ? -x : x` was a branch mispredicted every other
      // sample; flipping the sign bit is the same negation without it.
      const std::uint64_t sign = static_cast<std::uint64_t>(bits & 0x100u) << 55;
      return std::bit_cast<double>(std::bit_cast<std::uint64_t>(x) ^ sign);
    }
    return slow_path(layer, x, negative);
  }
  Xoshiro256 rng_;
  std::uint32_t spare_ = 0;
  bool have_spare_ = false;
};

}  // namespace deckhand::render
