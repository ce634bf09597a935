#pragma once
// Maps a device's free-running timer onto CLOCK_MONOTONIC.
//
// Model: a sample taken at device tick k arrives (its last byte read) at
//     t_arrival = t0 + P·k + L + d,      d ≥ 0,
// with P the true tick period (nominal × (1 + skew), skew tens of ppm and slowly varying), L the
// fixed part of the delay (the packet's time on the wire plus the device's own latency, known
// from the baud rate and configuration) and d the variable, non-negative part (scheduling,
// USB polling, the device pausing mid-packet). Because d ≥ 0 and its minimum over a few hundred
// samples is near 0, the lower envelope of (t_arrival − P_nominal·k) against k is a straight
// line whose slope is the skew: we keep the minimum per window, fit a line through the last
// windows' minima (least squares), and read the sample time off that line, minus L. The slope
// tracks the skew, so there is no drift however long it runs; jitter and stalls never move a
// minimum, so they never move the estimate. The estimate is clamped to be no later than the
// arrival minus L (causality).
//
// Tick counters wrap (uint16 on the GX1: every 429 s); unwrapping uses the arrival gap to
// count whole wraps, so a pause longer than a wrap period is not aliased. A tick counter that
// runs backwards or jumps beyond what the arrival gap allows (device reset) restarts the model.
//
// Never allocates (fixed history). Reentrant; one instance per device stream (thread-bound).
#include <array>
#include <cstddef>
#include <cstdint>

namespace deckhand::imu {

struct DeviceClockConfig {
  double nominal_tick_s = 6.5536e-3;
  int tick_bits = 16;
  std::int64_t fixed_latency_ns = 0;       // L
  std::int64_t window_ns = 2'000'000'000;  // one envelope point per window
  double max_skew_ppm = 2000.0;            // beyond this the fit is not believed (reset)
};

class DeviceClock {
 public:
  static constexpr std::size_t kHistory = 64;

  explicit DeviceClock(const DeviceClockConfig& config) noexcept;

  struct Mapped {
    std::int64_t t_ns = 0;   // estimated sample time
    std::int64_t ticks = 0;  // unwrapped ticks since the model (re)started
    bool restarted = false;  // this sample restarted the model
  };
  Mapped update(std::uint64_t raw_ticks, std::int64_t arrival_ns) noexcept;
  void reset() noexcept;

  double skew_ppm() const noexcept { return slope_ns_per_tick_ / nominal_ns_ * 1e6; }
  std::uint64_t restarts() const noexcept { return restarts_; }
  std::size_t envelope_points() const noexcept { return count_; }

 private:
  struct Point {
    double ticks;
    double residual_ns;
  };
  void close_window() noexcept;
  void refit() noexcept;

  DeviceClockConfig config_;
  double nominal_ns_;
  std::uint64_t modulus_;
  bool started_ = false;
  std::uint64_t last_raw_ = 0;
  std::int64_t last_arrival_ns_ = 0;
  std::int64_t ticks_ = 0;
  std::int64_t window_start_ns_ = 0;
  bool window_has_ = false;
  Point window_min_{};
  double all_min_residual_ns_ = 0;
  std::array<Point, kHistory> points_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  double intercept_ns_ = 0;       // residual at ticks = 0
  double slope_ns_per_tick_ = 0;  // correction to the nominal period
  bool fitted_ = false;
  std::uint64_t restarts_ = 0;
};

}  // namespace deckhand::imu
