#pragma once
// The autopilot's clock against ours: remote = offset + rate · local, where local is
// CLOCK_MONOTONIC and remote the autopilot's time since boot (both in ns). Estimated from
// TIMESYNC round trips (the answer's time against the midpoint of send and receive, good to
// half the round trip) and, where the autopilot does not answer TIMESYNC, from the boot time
// stamps of the messages it sends (one way: remote lags by the link's delay ≥ 0, so the offset
// is the lower envelope of local − remote / rate). A least-squares line over the newest samples
// gives the rate (1 + drift; a SITL at --speedup S runs S times faster than ours), and a sample
// far off the line (an autopilot reboot, a change of SITL speed-up) restarts the window, counted
// in steps().
//
// Thread-bound to the link's thread; no allocation.
#include <array>
#include <cstddef>
#include <cstdint>

namespace deckhand::telemetry {

struct ClockSyncSettings {
  double max_round_trip_s = 0.5;   // round trips slower than this are not used
  double step_threshold_s = 0.05;  // a sample this far off the line restarts the estimate
};

class ClockSync {
 public:
  static constexpr std::size_t kWindow = 32;
  explicit ClockSync(ClockSyncSettings s = {}) : s_(s) {}

  // TIMESYNC: our request left at local_send_ns, the answer carried remote_ns and arrived at
  // local_recv_ns. False when the sample was not used (too slow, or out of order).
  bool add_round_trip(std::int64_t local_send_ns, std::int64_t remote_ns,
                      std::int64_t local_recv_ns) noexcept;
  // A message stamped remote_ns (time_boot_ms, time_usec) that arrived at local_recv_ns. Used
  // only while there are no round trips.
  void add_one_way(std::int64_t remote_ns, std::int64_t local_recv_ns) noexcept;

  bool valid() const noexcept { return n_ > 0; }
  bool from_round_trips() const noexcept { return round_trips_; }
  std::int64_t to_remote(std::int64_t local_ns) const noexcept;
  std::int64_t to_local(std::int64_t remote_ns) const noexcept;
  // remote seconds per local second.
  double rate() const noexcept { return rate_; }
  double drift_ppm() const noexcept { return (rate_ - 1.0) * 1e6; }
  // remote − local at local time `at_local_ns` [ns].
  std::int64_t offset_ns(std::int64_t at_local_ns) const noexcept {
    return to_remote(at_local_ns) - at_local_ns;
  }
  double last_round_trip_s() const noexcept { return last_rtt_s_; }
  double residual_rms_s() const noexcept { return residual_rms_s_; }
  std::uint64_t samples() const noexcept { return samples_; }
  std::uint64_t steps() const noexcept { return steps_; }
  std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  struct Sample {
    std::int64_t local_ns;
    std::int64_t remote_ns;
  };
  void add(Sample s, double tolerance_s) noexcept;
  void fit() noexcept;

  ClockSyncSettings s_;
  std::array<Sample, kWindow> ring_{};
  std::size_t n_ = 0;
  std::size_t head_ = 0;  // next write
  bool round_trips_ = false;
  bool one_way_ = false;  // the window holds one-way samples (offset from the lower envelope)
  // The rate was fitted from this window: only then is a sample off the line a step (before,
  // a rate that changed with the step would make every sample look like another one).
  bool rate_from_window_ = false;
  // The line: remote = ref_remote_ + rate_ · (local − ref_local_).
  std::int64_t ref_local_ = 0;
  std::int64_t ref_remote_ = 0;
  double rate_ = 1.0;
  double last_rtt_s_ = 0.0;
  double residual_rms_s_ = 0.0;
  std::uint64_t samples_ = 0;
  std::uint64_t steps_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace deckhand::telemetry
