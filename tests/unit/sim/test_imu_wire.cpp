// The simulated IMU's bytes through the real encoders, parsers and converters (issue 9).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/alloc_counter.h"
#include "sim/imu_wire.h"

namespace deckhand::sim {
namespace {

constexpr double kWireG = imu::kStandardGravity_m_s2;
// The GX1 scales raw words by gain / 32768000 (3DM-GX1 manual): one count, in g or rad/s.
constexpr double kGx1GainDenominator = 32768000.0;
// Round to nearest float: at most half an ulp, 2^-24 relative.
const double kFloatHalfUlp = std::ldexp(1.0, -24);
const double kDoubleEps = std::ldexp(1.0, -52);

imu::ImuConfig wire_link(imu::ImuProtocol p, std::uint32_t baud) {
  imu::ImuConfig c;
  c.protocol = p;
  c.baud = baud;
  return c;
}

ImuWireDevice wire_device(imu::ImuProtocol p, std::uint32_t baud) {
  ImuWireDevice d;
  d.link = wire_link(p, baud);
  return d;
}

// Readings spread over ±`accel` m/s², ±`gyro` rad/s and any attitude short of the ±π wrap.
class WireReadings {
 public:
  WireReadings(double accel, double gyro) : accel_(accel), gyro_(gyro) {}
  ImuReading next() {
    ImuReading r;
    for (int k = 0; k < 3; ++k) {
      r.accel_B_m_s2[k] = accel_ * uniform();
      r.gyro_B_rad_s[k] = gyro_ * uniform();
    }
    r.attitude_NB = {1.5 * uniform(), 1.5 * uniform(), 3.0 * uniform()};
    return r;
  }

 private:
  double uniform() { return 2.0 * static_cast<double>(rng_()) / 4294967296.0 - 1.0; }
  std::mt19937 rng_{12345};
  double accel_, gyro_;
};

// The k-th sample time of a `rate_hz` stream on the simulator's clock (from 1 s, rounded).
std::int64_t wire_time(int k, double rate_hz) {
  return 1'000'000'000 + std::llround(k / rate_hz * 1e9);
}

TEST(ImuWire, NonePassesTheReadingThroughExactly) {
  ImuWire wire(wire_device(imu::ImuProtocol::kNone, 38400), 1000.0);
  WireReadings gen(200.0, 40.0);  // far beyond any device's range: nothing clips
  for (int i = 0; i < 500; ++i) {
    const ImuReading r = gen.next();
    const std::int64_t t = wire_time(i, 1000.0);
    est::ImuSample s;
    ASSERT_TRUE(wire.deliver(r, t, s));
    EXPECT_EQ(s.t_ns, t);
    EXPECT_EQ(s.gyro_rad_s, r.gyro_B_rad_s);
    EXPECT_EQ(s.accel_m_s2, r.accel_B_m_s2);
  }
  EXPECT_EQ(wire.stats().bytes, 0u);
  EXPECT_EQ(wire.stats().samples, 500u);
  EXPECT_EQ(wire.delay_ns(), 0);
}

TEST(ImuWire, Gx1RoundTripsWithinHalfACount) {
  // Non-default gains so the bound really comes from them.
  for (const std::uint8_t command :
       {imu::gx1::kCmdEulerAccelRate, imu::gx1::kCmdQuaternionVectors}) {
    SCOPED_TRACE(static_cast<int>(command));
    ImuWireDevice d = wire_device(imu::ImuProtocol::kGx1, 115200);
    d.link.gx1_command = command;
    d.gx1_gains.accel_gain_scale = 6300.0;
    d.gx1_gains.gyro_gain_scale = 8800.0;
    ImuWire wire(d, 100.0);
    const double accel_lsb = d.gx1_gains.accel_gain_scale / kGx1GainDenominator * kWireG;
    const double gyro_lsb = d.gx1_gains.gyro_gain_scale / kGx1GainDenominator;
    const double euler_lsb = 2.0 * kPi / 65536.0;
    // Full scale is 32767 counts; stay inside it.
    WireReadings gen(0.99 * 32767.0 * accel_lsb, 0.99 * 32767.0 * gyro_lsb);
    double worst_accel = 0.0, worst_gyro = 0.0;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const ImuReading r = gen.next();
      est::ImuSample s;
      ASSERT_TRUE(wire.deliver(r, wire_time(i, 100.0), s));
      for (int k = 0; k < 3; ++k) {
        const double ea = std::fabs(s.accel_m_s2[k] - r.accel_B_m_s2[k]);
        const double eg = std::fabs(s.gyro_rad_s[k] - r.gyro_B_rad_s[k]);
        // Half a count, and the few double roundings of scaling there and back.
        ASSERT_LE(ea, 0.5 * accel_lsb * (1.0 + 1e-9)) << i << " " << k;
        ASSERT_LE(eg, 0.5 * gyro_lsb * (1.0 + 1e-9)) << i << " " << k;
        worst_accel = std::max(worst_accel, ea);
        worst_gyro = std::max(worst_gyro, eg);
      }
      ASSERT_TRUE(wire.last().has_attitude);
      if (command == imu::gx1::kCmdEulerAccelRate) {
        const EulerZyx& a = wire.last().attitude_NB;
        EXPECT_LE(std::fabs(a.roll_rad - r.attitude_NB.roll_rad), 0.5 * euler_lsb * (1 + 1e-9));
        EXPECT_LE(std::fabs(a.pitch_rad - r.attitude_NB.pitch_rad), 0.5 * euler_lsb * (1 + 1e-9));
        EXPECT_LE(std::fabs(a.yaw_rad - r.attitude_NB.yaw_rad), 0.5 * euler_lsb * (1 + 1e-9));
      }
    }
    // The wire really quantises: somewhere the error is close to the half count.
    EXPECT_GT(worst_accel, 0.4 * accel_lsb);
    EXPECT_GT(worst_gyro, 0.4 * gyro_lsb);
    const ImuWireStats st = wire.stats();
    EXPECT_EQ(st.packets, static_cast<std::uint64_t>(n));
    EXPECT_EQ(st.samples, static_cast<std::uint64_t>(n));
    EXPECT_EQ(st.bytes, n * imu::gx1::reply_length(command));
    EXPECT_EQ(st.rejected, 0u);
  }
}

TEST(ImuWire, MipRoundTripsWithinHalfAFloatUlp) {
  ImuWire wire(wire_device(imu::ImuProtocol::kMip, 460800), 500.0);
  WireReadings gen(80.0, 10.0);
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const ImuReading r = gen.next();
    est::ImuSample s;
    ASSERT_TRUE(wire.deliver(r, wire_time(i, 500.0), s));
    for (int k = 0; k < 3; ++k) {
      // Gyro and angles: one rounding to float. Accel goes through g: two double roundings more.
      const double ga = std::fabs(r.gyro_B_rad_s[k]) * kFloatHalfUlp;
      const double aa = std::fabs(r.accel_B_m_s2[k]) * (kFloatHalfUlp + 2.0 * kDoubleEps);
      ASSERT_LE(std::fabs(s.gyro_rad_s[k] - r.gyro_B_rad_s[k]), ga) << i << " " << k;
      ASSERT_LE(std::fabs(s.accel_m_s2[k] - r.accel_B_m_s2[k]), aa) << i << " " << k;
    }
    const EulerZyx& a = wire.last().attitude_NB;
    ASSERT_TRUE(wire.last().has_attitude);
    EXPECT_LE(std::fabs(a.yaw_rad - r.attitude_NB.yaw_rad),
              std::fabs(r.attitude_NB.yaw_rad) * kFloatHalfUlp);
  }
  const ImuWireStats st = wire.stats();
  EXPECT_EQ(st.packets, static_cast<std::uint64_t>(n));
  // Every packet in exactly the format the driver asks for (its clock model assumes the size).
  EXPECT_EQ(wire.packet_bytes(), imu::mip::kStreamPacketBytes);
  EXPECT_EQ(st.bytes, n * imu::mip::kStreamPacketBytes);
  EXPECT_EQ(st.rejected, 0u);
}

// Arrival = sample + device latency + the packet's bytes at 10 bits each; the driver's clock
// model reads the sample time back from the device ticks, so it can be late by up to a tick.
void expect_timestamps(ImuWireDevice d, double rate_hz, double seconds) {
  d.link.device_latency_us = 500.0;
  ImuWire wire(d, rate_hz);
  const std::int64_t char_ns = 10 * std::int64_t{1'000'000'000} / d.link.baud;
  const std::int64_t delay = 500'000 + static_cast<std::int64_t>(wire.packet_bytes()) * char_ns;
  EXPECT_EQ(wire.delay_ns(), delay);
  const auto tick_ns = static_cast<std::int64_t>(std::llround(wire.tick_period_s() * 1e9));
  const double expected_tick = d.link.protocol == imu::ImuProtocol::kGx1
                                   ? imu::gx1::kDefaultTickPeriod_s
                                   : imu::mip::kDefaultTickPeriod_s;
  EXPECT_EQ(tick_ns, std::llround(expected_tick * 1e9));
  WireReadings gen(5.0, 1.0);
  std::int64_t last_t = 0, last_ticks = -1, worst_late = 0;
  const int n = static_cast<int>(seconds * rate_hz);
  for (int i = 0; i < n; ++i) {
    const std::int64_t t = wire_time(i, rate_hz);
    est::ImuSample s;
    ASSERT_TRUE(wire.deliver(gen.next(), t, s));
    ASSERT_EQ(wire.last().t_arrival_ns, t + delay) << i;
    ASSERT_GT(s.t_ns, last_t) << i;  // strictly increasing: the ticks are finer than the period
    ASSERT_LE(s.t_ns, t) << i;       // causal: never after the sample
    ASSERT_GT(s.t_ns, t - tick_ns) << i;
    ASSERT_GT(wire.last().device_ticks, last_ticks) << i;  // unwrapped across the timer's wrap
    worst_late = std::max(worst_late, t - s.t_ns);
    last_t = s.t_ns;
    last_ticks = wire.last().device_ticks;
  }
  EXPECT_EQ(wire.stats().samples, static_cast<std::uint64_t>(n));
  ::testing::Test::RecordProperty("worst_late_ns", std::to_string(worst_late));
}

TEST(ImuWire, Gx1TimestampsAreTheDriversWithinOneTick) {
  ImuWireDevice d = wire_device(imu::ImuProtocol::kGx1, 38400);
  d.ticks_at_zero = 65536 - 300;  // the 16-bit timer wraps 1 s into the run
  expect_timestamps(d, 100.0, 30.0);
}

TEST(ImuWire, MipTimestampsAreTheDriversWithinOneTick) {
  ImuWireDevice d = wire_device(imu::ImuProtocol::kMip, 230400);
  d.ticks_at_zero = 0xFFFFFFFFull - 100000;  // the 32-bit timestamp wraps 0.6 s into the run
  expect_timestamps(d, 200.0, 30.0);
}

TEST(ImuWire, Gx1SaturatesAtItsWordRange) {
  ImuWireDevice d = wire_device(imu::ImuProtocol::kGx1, 38400);
  ImuWire wire(d, 100.0);
  // The words are int16: +32767 and −32768 counts of gain / 32768000 (≈ gain / 1000 g, rad/s).
  const double accel_lsb = d.gx1_gains.accel_gain_scale / kGx1GainDenominator * kWireG;
  const double gyro_lsb = d.gx1_gains.gyro_gain_scale / kGx1GainDenominator;
  ImuReading r;
  r.accel_B_m_s2 = Vec3(20.0 * kWireG, -20.0 * kWireG, -kWireG);
  r.gyro_B_rad_s = Vec3(-50.0, 50.0, 0.1);
  est::ImuSample s;
  ASSERT_TRUE(wire.deliver(r, wire_time(0, 100.0), s));
  EXPECT_NEAR(s.accel_m_s2.x(), 32767.0 * accel_lsb, 1e-12);
  EXPECT_NEAR(s.accel_m_s2.y(), -32768.0 * accel_lsb, 1e-12);
  EXPECT_NEAR(s.accel_m_s2.z(), -kWireG, 0.5 * accel_lsb);
  EXPECT_NEAR(s.gyro_rad_s.x(), -32768.0 * gyro_lsb, 1e-12);
  EXPECT_NEAR(s.gyro_rad_s.y(), 32767.0 * gyro_lsb, 1e-12);
  EXPECT_NEAR(s.gyro_rad_s.z(), 0.1, 0.5 * gyro_lsb);
}

TEST(ImuWire, MipSaturatesAtTheSensorsFullScale) {
  ImuWireDevice d = wire_device(imu::ImuProtocol::kMip, 921600);
  d.mip_accel_range_m_s2 = 5.0 * kWireG;  // GX3-25 class
  d.mip_gyro_range_rad_s = 300.0 * kPi / 180.0;
  ImuWire clipped(d, 100.0);
  ImuReading r;
  r.accel_B_m_s2 = Vec3(9.0 * kWireG, -7.0 * kWireG, 2.0);
  r.gyro_B_rad_s = Vec3(-10.0, 6.0, 0.3);
  est::ImuSample s;
  ASSERT_TRUE(clipped.deliver(r, wire_time(0, 100.0), s));
  const double a = d.mip_accel_range_m_s2, g = d.mip_gyro_range_rad_s;
  const double ta = a * (kFloatHalfUlp + 2.0 * kDoubleEps), tg = g * kFloatHalfUlp;
  EXPECT_NEAR(s.accel_m_s2.x(), a, ta);
  EXPECT_NEAR(s.accel_m_s2.y(), -a, ta);
  EXPECT_NEAR(s.accel_m_s2.z(), 2.0, 2.0 * (kFloatHalfUlp + 2.0 * kDoubleEps));
  EXPECT_NEAR(s.gyro_rad_s.x(), -g, tg);
  EXPECT_NEAR(s.gyro_rad_s.y(), g, tg);
  EXPECT_NEAR(s.gyro_rad_s.z(), 0.3, 0.3 * kFloatHalfUlp);
  // Without a full scale, floats carry it.
  d.mip_accel_range_m_s2 = 0.0;
  d.mip_gyro_range_rad_s = 0.0;
  ImuWire open(d, 100.0);
  ASSERT_TRUE(open.deliver(r, wire_time(0, 100.0), s));
  EXPECT_NEAR(s.accel_m_s2.x(), 9.0 * kWireG, 9.0 * kWireG * (kFloatHalfUlp + 2.0 * kDoubleEps));
  EXPECT_NEAR(s.gyro_rad_s.x(), -10.0, 10.0 * kFloatHalfUlp);
}

TEST(ImuWire, RefusesALinkThatCannotCarryTheRate) {
  // GX1 0x31: 23 bytes at 38400 baud = 5.99 ms on the wire, so at most 166 packets/s.
  EXPECT_NO_THROW(ImuWire(wire_device(imu::ImuProtocol::kGx1, 38400), 166.0));
  EXPECT_THROW(ImuWire(wire_device(imu::ImuProtocol::kGx1, 38400), 200.0), std::invalid_argument);
  // MIP: 72 bytes at 115200 baud = 6.25 ms: 160 packets/s.
  EXPECT_NO_THROW(ImuWire(wire_device(imu::ImuProtocol::kMip, 115200), 160.0));
  EXPECT_THROW(ImuWire(wire_device(imu::ImuProtocol::kMip, 115200), 200.0), std::invalid_argument);
  EXPECT_THROW(ImuWire(wire_device(imu::ImuProtocol::kGx1, 38400), 0.0), std::invalid_argument);
  ImuWireDevice euler_only = wire_device(imu::ImuProtocol::kGx1, 38400);
  euler_only.link.gx1_command = imu::gx1::kCmdEuler;  // no rates or specific force in it
  EXPECT_THROW(ImuWire(euler_only, 50.0), std::invalid_argument);
}

TEST(ImuWire, NoAllocationPerSample) {
  ASSERT_TRUE(allocation_counter_active());
  for (const imu::ImuProtocol p :
       {imu::ImuProtocol::kNone, imu::ImuProtocol::kGx1, imu::ImuProtocol::kMip}) {
    ImuWire wire(wire_device(p, 460800), 200.0);
    WireReadings gen(20.0, 3.0);
    std::vector<ImuReading> readings(1000);
    for (ImuReading& r : readings) {
      r = gen.next();
    }
    est::ImuSample s;
    AllocationScope scope;
    for (int i = 0; i < 1000; ++i) {
      ASSERT_TRUE(wire.deliver(readings[static_cast<std::size_t>(i)], wire_time(i, 200.0), s));
    }
    EXPECT_EQ(scope.allocations(), 0u) << imu::to_string(p);
  }
}

}  // namespace
}  // namespace deckhand::sim
