#include "core/periodic_loop.h"

#include <cerrno>
#include <ctime>

#include "core/clock.h"

namespace deckhand {

namespace {
timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(ns % kNsPerS);
  return ts;
}
}  // namespace

PeriodicLoop::PeriodicLoop(std::int64_t period_ns, std::int64_t start_ns)
    : period_ns_(period_ns > 0 ? period_ns : 1),
      next_ns_(start_ns > 0 ? start_ns : monotonic_ns() + period_ns_) {}

std::int64_t PeriodicLoop::wait() {
  const std::int64_t now = monotonic_ns();
  if (last_deadline_ns_ >= 0) {
    const std::int64_t work_end = now - last_deadline_ns_;
    stats_.cycle_time.add(work_end);
    if (work_end * 10 > period_ns_ * 12) {
      ++stats_.long_cycles;
    }
    if (now > next_ns_) {
      ++stats_.overruns;
      // Skip every deadline already in the past rather than running them back to back.
      const std::int64_t missed = (now - next_ns_) / period_ns_ + 1;
      if (missed > 1) {
        stats_.skipped_deadlines += static_cast<std::uint64_t>(missed - 1);
      }
      next_ns_ += (missed - 1) * period_ns_;
    }
  }
  const timespec deadline = to_timespec(next_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
  const std::int64_t woke = monotonic_ns();
  stats_.wake_latency.add(woke - next_ns_);
  ++stats_.cycles;
  last_deadline_ns_ = next_ns_;
  next_ns_ += period_ns_;
  return last_deadline_ns_;
}

}  // namespace deckhand
