#include "telemetry/clock_sync.h"

#include <algorithm>
#include <cmath>

namespace deckhand::telemetry {

namespace {
constexpr double kNs = 1e-9;
// A line needs this much time between its samples before its slope is trusted.
constexpr double kMinSpanForRate_s = 0.5;
}  // namespace

bool ClockSync::add_round_trip(std::int64_t local_send_ns, std::int64_t remote_ns,
                               std::int64_t local_recv_ns) noexcept {
  const double rtt = static_cast<double>(local_recv_ns - local_send_ns) * kNs;
  if (rtt < 0.0 || rtt > s_.max_round_trip_s) {
    ++rejected_;
    return false;
  }
  last_rtt_s_ = rtt;
  if (!round_trips_ || one_way_) {
    n_ = 0;  // round trips replace one-way stamps
    one_way_ = false;
    rate_from_window_ = false;
  }
  round_trips_ = true;
  add({local_send_ns + (local_recv_ns - local_send_ns) / 2, remote_ns}, 0.5 * rtt);
  return true;
}

void ClockSync::add_one_way(std::int64_t remote_ns, std::int64_t local_recv_ns) noexcept {
  if (round_trips_) {
    return;
  }
  one_way_ = true;
  add({local_recv_ns, remote_ns}, 0.0);
}

void ClockSync::add(Sample s, double tolerance_s) noexcept {
  ++samples_;
  if (n_ > 0 && rate_from_window_) {
    const double err = static_cast<double>(s.remote_ns - to_remote(s.local_ns)) * kNs;
    if (std::abs(err) > s_.step_threshold_s + tolerance_s) {
      ++steps_;
      // Restart the window at this sample, keeping the rate until the new window fits its own
      // (a reboot keeps the rate; a new SITL speed-up is fitted half a second later).
      n_ = 0;
      rate_from_window_ = false;
    }
  }
  ring_[head_] = s;
  head_ = (head_ + 1) % kWindow;
  n_ = std::min(n_ + 1, kWindow);
  fit();
}

void ClockSync::fit() noexcept {
  const std::size_t first = (head_ + kWindow - n_) % kWindow;
  const Sample& newest = ring_[(head_ + kWindow - 1) % kWindow];
  const Sample& oldest = ring_[first];
  ref_local_ = newest.local_ns;
  ref_remote_ = newest.remote_ns;
  const double span = static_cast<double>(newest.local_ns - oldest.local_ns) * kNs;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n_; ++k) {
    const Sample& a = ring_[(first + k) % kWindow];
    mx += static_cast<double>(a.local_ns - ref_local_) * kNs;
    my += static_cast<double>(a.remote_ns - ref_remote_) * kNs;
  }
  mx /= static_cast<double>(n_);
  my /= static_cast<double>(n_);
  if (n_ >= 3 && span >= kMinSpanForRate_s) {
    double sxx = 0, sxy = 0;
    for (std::size_t k = 0; k < n_; ++k) {
      const Sample& a = ring_[(first + k) % kWindow];
      const double x = static_cast<double>(a.local_ns - ref_local_) * kNs - mx;
      const double y = static_cast<double>(a.remote_ns - ref_remote_) * kNs - my;
      sxx += x * x;
      sxy += x * y;
    }
    if (sxx > 0) {
      rate_ = sxy / sxx;
      rate_from_window_ = true;
    }
  }
  // Intercept at the newest sample: the mean (round trips), or the envelope (one way: the
  // least-delayed stamp, largest remote − rate · local).
  double intercept = my - rate_ * mx;
  if (one_way_) {
    intercept = -1e300;
    for (std::size_t k = 0; k < n_; ++k) {
      const Sample& a = ring_[(first + k) % kWindow];
      const double x = static_cast<double>(a.local_ns - ref_local_) * kNs;
      const double y = static_cast<double>(a.remote_ns - ref_remote_) * kNs;
      intercept = std::max(intercept, y - rate_ * x);
    }
  }
  ref_remote_ += static_cast<std::int64_t>(std::llround(intercept * 1e9));
  double ss = 0;
  for (std::size_t k = 0; k < n_; ++k) {
    const Sample& a = ring_[(first + k) % kWindow];
    const double e = static_cast<double>(a.remote_ns - to_remote(a.local_ns)) * kNs;
    ss += e * e;
  }
  residual_rms_s_ = std::sqrt(ss / static_cast<double>(n_));
}

std::int64_t ClockSync::to_remote(std::int64_t local_ns) const noexcept {
  return ref_remote_ + static_cast<std::int64_t>(
                           std::llround(rate_ * static_cast<double>(local_ns - ref_local_)));
}

std::int64_t ClockSync::to_local(std::int64_t remote_ns) const noexcept {
  return ref_local_ + static_cast<std::int64_t>(
                          std::llround(static_cast<double>(remote_ns - ref_remote_) / rate_));
}

}  // namespace deckhand::telemetry
