#include "core/latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace deckhand {

namespace {
constexpr std::int64_t kLinearLimitNs = LatencyHistogram::kLinearBins * 1000;
}

int LatencyHistogram::bin_of(std::int64_t value_ns) noexcept {
  if (value_ns < 0) {
    value_ns = 0;
  }
  if (value_ns < kLinearLimitNs) {
    return static_cast<int>(value_ns / 1000);
  }
  // Octave and eighth within it, from integer arithmetic only (deterministic everywhere).
  std::int64_t base = kLinearLimitNs;
  for (int octave = 0; octave < kOctaves; ++octave) {
    if (value_ns < 2 * base) {
      const std::int64_t step = base / kLogBinsPerOctave;
      const int sub = static_cast<int>((value_ns - base) / step);
      return kLinearBins + octave * kLogBinsPerOctave + std::min(sub, kLogBinsPerOctave - 1);
    }
    base *= 2;
  }
  return kBins - 1;
}

std::int64_t LatencyHistogram::bin_upper_ns(int bin) noexcept {
  if (bin < kLinearBins) {
    return static_cast<std::int64_t>(bin + 1) * 1000;
  }
  if (bin >= kBins - 1) {
    return INT64_MAX;
  }
  const int octave = (bin - kLinearBins) / kLogBinsPerOctave;
  const int sub = (bin - kLinearBins) % kLogBinsPerOctave;
  const std::int64_t base = kLinearLimitNs << octave;
  return base + (base / kLogBinsPerOctave) * (sub + 1);
}

void LatencyHistogram::add(std::int64_t value_ns) noexcept {
  ++bins_[static_cast<std::size_t>(bin_of(value_ns))];
  if (count_ == 0) {
    min_ns_ = max_ns_ = value_ns;
  } else {
    min_ns_ = std::min(min_ns_, value_ns);
    max_ns_ = std::max(max_ns_, value_ns);
  }
  ++count_;
  const double v = static_cast<double>(value_ns);
  sum_ += v;
  sum_sq_ += v * v;
}

double LatencyHistogram::mean_ns() const noexcept {
  return count_ ? sum_ / static_cast<double>(count_) : 0.0;
}

double LatencyHistogram::stddev_ns() const noexcept {
  if (count_ < 2) {
    return 0.0;
  }
  const double n = static_cast<double>(count_);
  const double var = (sum_sq_ - sum_ * sum_ / n) / (n - 1.0);
  return var > 0.0 ? std::sqrt(var) : 0.0;
}

std::int64_t LatencyHistogram::quantile_ns(double q) const noexcept {
  if (count_ == 0) {
    return 0;
  }
  q = std::clamp(q, 0.0, 1.0);
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= std::max<std::uint64_t>(target, 1)) {
      return std::min(bin_upper_ns(b), max_ns_);
    }
  }
  return max_ns_;
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  if (other.count_ == 0) {
    return;
  }
  for (std::size_t b = 0; b < bins_.size(); ++b) {
    bins_[b] += other.bins_[b];
  }
  min_ns_ = count_ ? std::min(min_ns_, other.min_ns_) : other.min_ns_;
  max_ns_ = count_ ? std::max(max_ns_, other.max_ns_) : other.max_ns_;
  count_ += other.count_;
  sum_ += other.sum_;
  sum_sq_ += other.sum_sq_;
}

}  // namespace deckhand
