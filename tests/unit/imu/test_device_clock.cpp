// DeviceClock against a simulated hour of a GX1: a skewed crystal, serial transmission delay,
// exponential scheduling jitter and occasional stalls, the uint16 timer wrapping every 429 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "imu/device_clock.h"

namespace deckhand::imu {
namespace {

struct Sim {
  double skew_ppm = 80.0;       // device crystal fast by 80 ppm
  double ticks_per_sample = 2;  // continuous mode: one sample every 2 ticks (≈ 76 Hz)
  double wire_ns = 5.99e6;      // 23 bytes × 10 bits at 38400 baud
  double jitter_mean_ns = 1.5e6;
  double stall_probability = 0.002;
  double stall_ns = 60e6;  // the device "pauses mid-packet"
  std::int64_t t0_ns = 123'456'789'000;
};

struct Errors {
  double max_abs_after_warmup_ns = 0;
  double mean_last_minute_ns = 0;
  double naive_drift_ns = 0;  // a model without skew, for comparison
  double skew_ppm = 0;
};

Errors run(const Sim& sim, double seconds, std::uint64_t seed) {
  DeviceClockConfig cfg;
  cfg.nominal_tick_s = 6.5536e-3;
  cfg.tick_bits = 16;
  cfg.fixed_latency_ns = static_cast<std::int64_t>(sim.wire_ns);
  DeviceClock clock(cfg);
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> jitter(1.0 / sim.jitter_mean_ns);
  std::uniform_real_distribution<double> u(0.0, 1.0);

  const double true_tick_ns = 6.5536e6 / (1.0 + sim.skew_ppm * 1e-6);
  const auto samples =
      static_cast<std::int64_t>(seconds * 1e9 / (true_tick_ns * sim.ticks_per_sample));
  Errors e;
  double sum_last = 0;
  int n_last = 0;
  double first_naive = 0;
  for (std::int64_t i = 0; i < samples; ++i) {
    const auto ticks =
        static_cast<std::uint64_t>(i * static_cast<std::int64_t>(sim.ticks_per_sample)) + 40000;
    const double t_true = static_cast<double>(sim.t0_ns) +
                          static_cast<double>(i) * sim.ticks_per_sample * true_tick_ns;
    double delay = sim.wire_ns + jitter(rng);
    if (u(rng) < sim.stall_probability) {
      delay += sim.stall_ns;
    }
    const auto arrival = static_cast<std::int64_t>(t_true + delay);
    const auto m = clock.update(ticks & 0xFFFF, arrival);
    EXPECT_FALSE(m.restarted) << i;
    const double err = static_cast<double>(m.t_ns) - t_true;
    const double elapsed_s = (t_true - static_cast<double>(sim.t0_ns)) / 1e9;
    if (elapsed_s > 20.0) {
      e.max_abs_after_warmup_ns = std::max(e.max_abs_after_warmup_ns, std::fabs(err));
    }
    if (elapsed_s > seconds - 60.0) {
      sum_last += err;
      ++n_last;
    }
    const double naive =
        static_cast<double>(m.ticks) * 6.5536e6 - (t_true - static_cast<double>(sim.t0_ns));
    if (i == 0) {
      first_naive = naive;
    }
    e.naive_drift_ns = naive - first_naive;
  }
  e.mean_last_minute_ns = n_last ? sum_last / n_last : 0;
  e.skew_ppm = clock.skew_ppm();
  return e;
}

TEST(DeviceClock, NoDriftOverAnHour) {
  const Sim sim;
  const Errors e = run(sim, 3600.0, 1);
  std::printf(
      "simulated hour: max |error| after 20 s %.1f us, last-minute mean %.1f us, "
      "skew %.3f ppm, naive drift %.1f ms\n",
      e.max_abs_after_warmup_ns / 1e3, e.mean_last_minute_ns / 1e3, e.skew_ppm,
      e.naive_drift_ns / 1e6);
  // Without modelling the skew, the tick timeline drifts by 80 ppm × 3600 s ≈ 288 ms ...
  EXPECT_GT(std::fabs(e.naive_drift_ns), 250e6);
  // ... with it, every sample after the first 20 s is within 0.1 ms of the truth, and the last
  // minute's mean error is as small as the first's: no drift.
  EXPECT_LT(e.max_abs_after_warmup_ns, 0.1e6);
  EXPECT_LT(std::fabs(e.mean_last_minute_ns), 0.05e6);
  EXPECT_NEAR(e.skew_ppm, -80.0 / (1 + 80e-6), 0.5);  // fast device → shorter true tick
}

TEST(DeviceClock, SlowCrystalAndNoJitter) {
  Sim sim;
  sim.skew_ppm = -150.0;
  sim.jitter_mean_ns = 1.0;
  sim.stall_probability = 0;
  const Errors e = run(sim, 900.0, 2);
  EXPECT_LT(e.max_abs_after_warmup_ns, 0.05e6);
}

TEST(DeviceClock, UnwrapsAcrossLongPauses) {
  DeviceClockConfig cfg;
  cfg.nominal_tick_s = 6.5536e-3;
  cfg.tick_bits = 16;
  DeviceClock clock(cfg);
  const std::int64_t tick_ns = 6'553'600;
  std::int64_t t = 1'000'000'000;
  std::uint64_t ticks = 65000;
  for (int i = 0; i < 100; ++i, ticks += 2, t += 2 * tick_ns) {
    clock.update(ticks & 0xFFFF, t);
  }
  const auto before = clock.update(ticks & 0xFFFF, t);
  // Silence for 1.5 wrap periods (the cable was pulled): 98304 ticks.
  ticks += 98304;
  t += 98304 * tick_ns;
  const auto after = clock.update(ticks & 0xFFFF, t);
  EXPECT_FALSE(after.restarted);
  EXPECT_EQ(after.ticks - before.ticks, 98304);
  EXPECT_NEAR(static_cast<double>(after.t_ns - before.t_ns), 98304.0 * tick_ns, 1e3);
}

TEST(DeviceClock, RestartsWhenTheDeviceResets) {
  DeviceClockConfig cfg;
  cfg.nominal_tick_s = 6.5536e-3;
  cfg.tick_bits = 16;
  DeviceClock clock(cfg);
  std::int64_t t = 0;
  for (std::uint64_t k = 30000; k < 30200; k += 2, t += 13'107'200) {
    EXPECT_FALSE(clock.update(k, t).restarted);
  }
  // Power-cycled: the timer starts again from 0 a moment later.
  const auto m = clock.update(0, t);
  EXPECT_TRUE(m.restarted);
  EXPECT_EQ(m.ticks, 0);
  EXPECT_EQ(m.t_ns, t);
  EXPECT_EQ(clock.restarts(), 1u);
}

TEST(DeviceClock, NeverLaterThanArrivalMinusLatency) {
  DeviceClockConfig cfg;
  cfg.nominal_tick_s = 1e-3;
  cfg.tick_bits = 32;
  cfg.fixed_latency_ns = 500'000;
  DeviceClock clock(cfg);
  std::mt19937 rng(3);
  for (std::int64_t k = 0; k < 20000; ++k) {
    const std::int64_t arrival =
        k * 1'000'000 + 500'000 + static_cast<std::int64_t>(rng() % 300'000);
    const auto m = clock.update(static_cast<std::uint64_t>(k), arrival);
    ASSERT_LE(m.t_ns, arrival - 500'000);
  }
}

}  // namespace
}  // namespace deckhand::imu
