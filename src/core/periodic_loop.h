#pragma once
// A fixed-rate loop on clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): absolute deadlines, so
// the period does not drift with the work done in each cycle. Records wake-up latency (how late
// the kernel woke us after the deadline) in a histogram and counts overruns: cycles whose work
// ended after the next deadline (ArduPilot's loop monitor counts >120 % of the period; we count
// both). After an overrun the schedule skips the missed deadlines instead of bursting.
// Thread-bound to the thread that runs the loop.
#include <cstdint>

#include "core/latency_histogram.h"

namespace deckhand {

struct LoopStats {
  LatencyHistogram wake_latency;  // deadline → actual wake-up
  LatencyHistogram cycle_time;    // deadline → end of work (wait() called again)
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;     // work ran past the next deadline
  std::uint64_t long_cycles = 0;  // work took more than 120 % of the period
  std::uint64_t skipped_deadlines = 0;
};

class PeriodicLoop {
 public:
  explicit PeriodicLoop(std::int64_t period_ns, std::int64_t start_ns = 0);

  // Sleeps until the next deadline and returns it (the nominal time of this cycle).
  std::int64_t wait();
  std::int64_t period_ns() const noexcept { return period_ns_; }
  const LoopStats& stats() const noexcept { return stats_; }
  void reset_stats() noexcept { stats_ = LoopStats{}; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_;
  std::int64_t last_deadline_ns_ = -1;
  LoopStats stats_;
};

}  // namespace deckhand
