#pragma once
// Fixed-size latency histogram: no allocation, O(1) insert, value semantics (copy it into a
// Mailbox to publish a snapshot). Bins are 1 µs wide up to 100 µs, then logarithmic (8 per
// octave) up to ~17 s; exact min, max, mean and standard deviation are kept alongside.
// Reentrant; one writer per instance.
#include <array>
#include <cstdint>

namespace deckhand {

class LatencyHistogram {
 public:
  static constexpr int kLinearBins = 100;  // [0,1) µs ... [99,100) µs
  static constexpr int kLogBinsPerOctave = 8;
  static constexpr int kOctaves = 18;  // 100 µs * 2^18 ≈ 26 s
  static constexpr int kBins = kLinearBins + kLogBinsPerOctave * kOctaves + 1;  // + overflow

  void add(std::int64_t value_ns) noexcept;
  void clear() noexcept { *this = LatencyHistogram{}; }

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  double mean_ns() const noexcept;
  double stddev_ns() const noexcept;
  // Upper edge of the bin holding quantile q in [0,1] (an upper bound on the true quantile,
  // tight to 1 µs below 100 µs and to 9 % above), clamped to max_ns().
  std::int64_t quantile_ns(double q) const noexcept;
  std::uint64_t bin_count(int bin) const noexcept { return bins_[static_cast<std::size_t>(bin)]; }
  static int bin_of(std::int64_t value_ns) noexcept;
  static std::int64_t bin_upper_ns(int bin) noexcept;

  // Merges another histogram's counts (for summaries across threads or runs).
  void merge(const LatencyHistogram& other) noexcept;

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ = 0.0;
  double sum_sq_ = 0.0;
};

}  // namespace deckhand
