#include "imu/device_clock.h"

#include <algorithm>
#include <cmath>

namespace deckhand::imu {

DeviceClock::DeviceClock(const DeviceClockConfig& config) noexcept
    : config_(config),
      nominal_ns_(config.nominal_tick_s * 1e9),
      modulus_(config.tick_bits >= 64 ? 0 : (std::uint64_t{1} << config.tick_bits)) {}

void DeviceClock::reset() noexcept {
  started_ = false;
  ticks_ = 0;
  window_has_ = false;
  head_ = 0;
  count_ = 0;
  intercept_ns_ = 0;
  slope_ns_per_tick_ = 0;
  fitted_ = false;
}

DeviceClock::Mapped DeviceClock::update(std::uint64_t raw_ticks, std::int64_t arrival_ns) noexcept {
  Mapped m;
  if (modulus_ != 0) {
    raw_ticks &= modulus_ - 1;
  }
  if (started_) {
    const std::uint64_t delta =
        modulus_ == 0 ? raw_ticks - last_raw_ : (raw_ticks - last_raw_) & (modulus_ - 1);
    // Whole wraps the arrival gap allows for (a pause longer than one wrap period).
    const double gap_ticks = static_cast<double>(arrival_ns - last_arrival_ns_) / nominal_ns_;
    std::int64_t wraps = 0;
    if (modulus_ != 0) {
      const double m_d = static_cast<double>(modulus_);
      wraps =
          std::max<std::int64_t>(0, std::llround((gap_ticks - static_cast<double>(delta)) / m_d));
    }
    const double step =
        static_cast<double>(delta) + static_cast<double>(wraps) * static_cast<double>(modulus_);
    // A counter that went backwards shows up as a step near a full wrap with a short arrival
    // gap; a reset device as a step far from what the gap allows. Either way, restart.
    const double tolerance = 0.25 * gap_ticks + 2.0 * 1e9 / nominal_ns_;  // ±25 % or 2 s
    if (std::fabs(step - gap_ticks) > tolerance) {
      reset();
      ++restarts_;
      m.restarted = true;
    } else {
      ticks_ += static_cast<std::int64_t>(step);
    }
  }
  const bool fresh = !started_;
  if (fresh) {
    started_ = true;
    ticks_ = 0;
    window_start_ns_ = arrival_ns;
    window_has_ = false;
  }
  last_raw_ = raw_ticks;
  last_arrival_ns_ = arrival_ns;

  const double k = static_cast<double>(ticks_);
  const double residual = static_cast<double>(arrival_ns) - nominal_ns_ * k;
  if (!window_has_ || residual < window_min_.residual_ns) {
    window_min_ = {k, residual};
    window_has_ = true;
  }
  all_min_residual_ns_ = fresh ? residual : std::min(all_min_residual_ns_, residual);
  if (arrival_ns - window_start_ns_ >= config_.window_ns) {
    close_window();
    window_start_ns_ = arrival_ns;
  }

  double line;
  if (fitted_) {
    line = intercept_ns_ + slope_ns_per_tick_ * k;
    // The current window may already show the line is too high (arrivals earlier than it
    // allows): the envelope cannot be above an observed arrival.
    line = std::min(line, window_min_.residual_ns + slope_ns_per_tick_ * (k - window_min_.ticks));
  } else {
    line = std::min(all_min_residual_ns_, window_min_.residual_ns);
  }
  const double t = nominal_ns_ * k + line - static_cast<double>(config_.fixed_latency_ns);
  const double latest = static_cast<double>(arrival_ns - config_.fixed_latency_ns);
  m.t_ns = static_cast<std::int64_t>(std::llround(std::min(t, latest)));
  m.ticks = ticks_;
  return m;
}

void DeviceClock::close_window() noexcept {
  points_[head_] = window_min_;
  head_ = (head_ + 1) % kHistory;
  count_ = std::min(count_ + 1, kHistory);
  window_has_ = false;
  refit();
}

void DeviceClock::refit() noexcept {
  if (count_ < 2) {
    intercept_ns_ = points_[(head_ + kHistory - 1) % kHistory].residual_ns;
    slope_ns_per_tick_ = 0;
    fitted_ = true;
    return;
  }
  // Least squares on centred coordinates (ticks up to ~1e6 per hour, residuals ~1e12 ns).
  double mk = 0;
  double mr = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    mk += points_[i].ticks;
    mr += points_[i].residual_ns;
  }
  mk /= static_cast<double>(count_);
  mr /= static_cast<double>(count_);
  double skk = 0;
  double skr = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const double dk = points_[i].ticks - mk;
    skk += dk * dk;
    skr += dk * (points_[i].residual_ns - mr);
  }
  double slope = skk > 0 ? skr / skk : 0.0;
  const double max_slope = config_.max_skew_ppm * 1e-6 * nominal_ns_;
  slope = std::clamp(slope, -max_slope, max_slope);
  // The line goes through the lowest point's side: shift it down so no envelope point lies
  // below it (a least-squares line through minima still sits in their middle).
  double intercept = mr - slope * mk;
  for (std::size_t i = 0; i < count_; ++i) {
    intercept = std::min(intercept, points_[i].residual_ns - slope * points_[i].ticks);
  }
  intercept_ns_ = intercept;
  slope_ns_per_tick_ = slope;
  fitted_ = true;
}

}  // namespace deckhand::imu
