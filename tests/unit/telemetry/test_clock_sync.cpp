// The autopilot's clock against ours: offset and rate from TIMESYNC round trips (a SITL at
// speed-up 3 runs three times faster), from one-way boot stamps (the lower envelope of the
// link delay), and a restart when the autopilot reboots.
#include <gtest/gtest.h>

#include <random>

#include "core/alloc_counter.h"
#include "telemetry/clock_sync.h"

namespace deckhand::telemetry {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

TEST(ClockSync, RoundTripsGiveOffsetAndRate) {
  ClockSync c;
  std::mt19937 rng(1);
  std::uniform_int_distribution<std::int64_t> delay(100'000, 3'000'000);  // 0.1-3 ms each way
  const double rate = 3.0;
  const std::int64_t offset = -5 * kS;  // remote = offset + rate * local
  auto remote_at = [&](std::int64_t local) {
    return offset + static_cast<std::int64_t>(rate * static_cast<double>(local));
  };
  AllocationScope scope;
  for (int i = 0; i < 40; ++i) {
    const std::int64_t send = 100 * kS + i * (kS / 10);
    const std::int64_t d1 = delay(rng), d2 = delay(rng);
    ASSERT_TRUE(c.add_round_trip(send, remote_at(send + d1), send + d1 + d2));
  }
  EXPECT_EQ(scope.allocations(), 0u);
  ASSERT_TRUE(c.valid());
  EXPECT_TRUE(c.from_round_trips());
  EXPECT_NEAR(c.rate(), rate, 1e-3);
  const std::int64_t probe = 104 * kS;
  // Round-trip asymmetry bounds the offset error: ±rtt/2 ≈ 3 ms of local time, ×rate.
  EXPECT_NEAR(static_cast<double>(c.to_remote(probe) - remote_at(probe)) * 1e-9, 0.0, 0.01);
  EXPECT_NEAR(static_cast<double>(c.to_local(remote_at(probe)) - probe) * 1e-9, 0.0, 0.004);
  EXPECT_NEAR(c.drift_ppm(), 2e6, 1e3);
}

TEST(ClockSync, OneWayStampsTakeTheLeastDelayed) {
  ClockSync c;
  std::mt19937 rng(2);
  std::exponential_distribution<double> delay_s(1.0 / 0.004);  // mean 4 ms, some near 0
  const double ppm = 80e-6;
  for (int i = 0; i < 200; ++i) {
    const std::int64_t sent_local = 10 * kS + i * (kS / 50);
    const std::int64_t remote =
        static_cast<std::int64_t>(static_cast<double>(sent_local) * (1.0 + ppm)) + 2 * kS;
    c.add_one_way(remote, sent_local + static_cast<std::int64_t>(delay_s(rng) * 1e9));
  }
  ASSERT_TRUE(c.valid());
  EXPECT_FALSE(c.from_round_trips());
  const std::int64_t probe = 13 * kS;
  const std::int64_t want =
      static_cast<std::int64_t>(static_cast<double>(probe) * (1.0 + ppm)) + 2 * kS;
  // The envelope of 32 exponential delays sits within ~1 ms of zero delay.
  EXPECT_NEAR(static_cast<double>(c.to_remote(probe) - want) * 1e-9, 0.0, 0.002);
}

TEST(ClockSync, RebootRestartsTheWindow) {
  ClockSync c;
  for (int i = 0; i < 20; ++i) {
    const std::int64_t t = kS + i * (kS / 10);
    c.add_round_trip(t, 50 * kS + t, t + 1'000'000);
  }
  ASSERT_NEAR(static_cast<double>(c.offset_ns(3 * kS)) * 1e-9, 50.0, 1e-3);
  // The autopilot rebooted: its clock starts again near zero.
  for (int i = 0; i < 5; ++i) {
    const std::int64_t t = 4 * kS + i * (kS / 10);
    c.add_round_trip(t, (t - 4 * kS) + kS / 2, t + 1'000'000);
  }
  EXPECT_EQ(c.steps(), 1u);
  EXPECT_NEAR(static_cast<double>(c.offset_ns(5 * kS)) * 1e-9, -3.5, 1e-3);
}

TEST(ClockSync, SlowRoundTripsAreRejected) {
  ClockSync c;
  EXPECT_FALSE(c.add_round_trip(0, 10, 2 * kS));
  EXPECT_FALSE(c.valid());
  EXPECT_EQ(c.rejected(), 1u);
}

}  // namespace
}  // namespace deckhand::telemetry
