#include <gtest/gtest.h>

#include <ctime>

#include "core/clock.h"
#include "core/periodic_loop.h"

namespace deckhand {
namespace {

void busy_sleep_ns(std::int64_t ns) {
  timespec ts{0, static_cast<long>(ns)};
  nanosleep(&ts, nullptr);
}

TEST(PeriodicLoop, DeadlinesAdvanceByExactlyOnePeriod) {
  PeriodicLoop loop(2 * kNsPerMs);
  std::int64_t prev = loop.wait();
  for (int i = 0; i < 10; ++i) {
    const std::int64_t d = loop.wait();
    // Absolute schedule: deadlines stay on the grid (a loaded machine may skip some, never
    // shift them).
    EXPECT_GT(d, prev);
    EXPECT_EQ((d - prev) % (2 * kNsPerMs), 0);
    prev = d;
    EXPECT_GE(monotonic_ns(), d);  // never woken before the deadline
  }
  EXPECT_EQ(loop.stats().cycles, 11u);
  EXPECT_EQ(loop.stats().wake_latency.count(), 11u);
  EXPECT_GE(loop.stats().wake_latency.min_ns(), 0);
}

TEST(PeriodicLoop, OverrunIsCountedAndMissedDeadlinesSkipped) {
  PeriodicLoop loop(1 * kNsPerMs);
  loop.wait();
  busy_sleep_ns(5 * kNsPerMs);  // work far longer than the period
  const std::int64_t late = loop.wait();
  const std::int64_t after = loop.wait();
  EXPECT_GE(loop.stats().overruns, 1u);
  EXPECT_GE(loop.stats().long_cycles, 1u);
  EXPECT_GE(loop.stats().skipped_deadlines, 3u);
  EXPECT_EQ((after - late) % kNsPerMs, 0);  // back on the grid, no burst of catch-up cycles
}

}  // namespace
}  // namespace deckhand
