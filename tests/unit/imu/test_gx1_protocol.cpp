#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "core/alloc_counter.h"
#include "imu/gx1_protocol.h"

namespace deckhand::imu::gx1 {
namespace {

std::vector<std::uint8_t> euler_packet(const DeviceState& s, std::uint16_t ticks,
                                       const Gains& g = {}) {
  std::vector<std::uint8_t> out(kMaxReplyBytes);
  out.resize(encode_euler_accel_rate(s, g, ticks, out));
  return out;
}

DeviceState example_state() {
  DeviceState s;
  s.attitude_NB = {deg_to_rad(10.0), deg_to_rad(-5.0), deg_to_rad(170.0)};
  s.accel_B_m_s2 = Vec3(0.5, -0.25, -9.80665);
  s.gyro_B_rad_s = Vec3(0.1, -0.2, 0.3);
  return s;
}

TEST(Gx1, ChecksumIsHeaderPlusBigEndianWords) {
  // 0x28 reply: value 8500 (0x2134), ticks 0x0102 → 0x28 + 0x2134 + 0x0102 = 0x225E.
  const std::uint8_t head[] = {0x28, 0x21, 0x34, 0x01, 0x02};
  EXPECT_EQ(checksum(head), 0x225E);
  std::uint8_t out[7];
  const std::uint16_t words[] = {8500, 0x0102};
  ASSERT_EQ(encode_reply(kCmdReadEeprom, words, out), 7u);
  EXPECT_EQ(out[5], 0x22);
  EXPECT_EQ(out[6], 0x5E);
  // The sum wraps mod 65536.
  const std::uint16_t big[] = {0xFFFF, 0xFFFF};
  ASSERT_EQ(encode_reply(kCmdReadEeprom, big, out), 7u);
  EXPECT_EQ((out[5] << 8) | out[6], (0x28 + 0xFFFF + 0xFFFF) & 0xFFFF);
}

TEST(Gx1, RoundTripsPhysicalValuesThroughRawWords) {
  const Gains g{8500, 7000, 2000};
  const DeviceState s = example_state();
  const auto bytes = euler_packet(s, 1234, g);
  ASSERT_EQ(bytes.size(), 23u);
  Parser parser;
  int n = 0;
  parser.feed(bytes, [&](const Packet& p, std::size_t end) {
    EXPECT_EQ(end, 23u);
    EXPECT_EQ(p.command, kCmdEulerAccelRate);
    EXPECT_EQ(p.ticks(), 1234);
    ImuSample out;
    ASSERT_TRUE(to_sample(p, g, out));
    ASSERT_TRUE(out.has_attitude);
    // Quantisation: 360/65536 deg, 32768000/gain counts per g or rad/s.
    EXPECT_NEAR(out.attitude_NB.roll_rad, s.attitude_NB.roll_rad, 2 * kPi / 65536);
    EXPECT_NEAR(out.attitude_NB.pitch_rad, s.attitude_NB.pitch_rad, 2 * kPi / 65536);
    EXPECT_NEAR(out.attitude_NB.yaw_rad, s.attitude_NB.yaw_rad, 2 * kPi / 65536);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(out.accel_B_m_s2[k], s.accel_B_m_s2[k], 9.81 * 8500 / 32768000.0);
      EXPECT_NEAR(out.gyro_B_rad_s[k], s.gyro_B_rad_s[k], 7000 / 32768000.0);
    }
    ++n;
  });
  EXPECT_EQ(n, 1);
}

TEST(Gx1, KnownRawWordsConvertAsTheManualSays) {
  // accel raw 3855 with AccelGainScale 8500: 3855 / (32768000 / 8500) = 1.00000 g.
  // rate raw 4681 with GyroGainScale 7000: 4681 / (32768000 / 7000) ≈ 1.0000 rad/s.
  // roll raw 16384 = 90°.
  const std::uint16_t words[10] = {16384, 0, static_cast<std::uint16_t>(-8192), 0, 0, 3855, 4681, 0,
                                   0,     7};
  std::uint8_t bytes[23];
  ASSERT_EQ(encode_reply(kCmdEulerAccelRate, words, bytes), 23u);
  Parser parser;
  ImuSample s;
  parser.feed(bytes, [&](const Packet& p, std::size_t) { ASSERT_TRUE(to_sample(p, {}, s)); });
  EXPECT_NEAR(rad_to_deg(s.attitude_NB.roll_rad), 90.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(s.attitude_NB.yaw_rad), -45.0, 1e-9);
  EXPECT_NEAR(s.accel_B_m_s2.z(), 3855.0 * 8500 / 32768000.0 * kStandardGravity_m_s2, 1e-12);
  EXPECT_NEAR(s.accel_B_m_s2.z(), kStandardGravity_m_s2, 1e-3);
  EXPECT_NEAR(s.gyro_B_rad_s.x(), 1.0, 1e-4);
}

TEST(Gx1, QuaternionPacketGivesTheSameAttitude) {
  const Gains g{};
  const DeviceState s = example_state();
  std::uint8_t bytes[31];
  ASSERT_EQ(encode_quaternion_vectors(s, g, 99, bytes), 31u);
  Parser parser;
  ImuSample out;
  int n = 0;
  parser.feed(bytes, [&](const Packet& p, std::size_t) {
    ASSERT_TRUE(to_sample(p, g, out));
    ++n;
  });
  ASSERT_EQ(n, 1);
  // 1/8192 per quaternion element ≈ 0.014° of rotation.
  EXPECT_NEAR(wrap_pi(out.attitude_NB.roll_rad - s.attitude_NB.roll_rad), 0.0, 5e-4);
  EXPECT_NEAR(wrap_pi(out.attitude_NB.pitch_rad - s.attitude_NB.pitch_rad), 0.0, 5e-4);
  EXPECT_NEAR(wrap_pi(out.attitude_NB.yaw_rad - s.attitude_NB.yaw_rad), 0.0, 5e-4);
  EXPECT_NEAR(out.gyro_B_rad_s.z(), 0.3, 1e-3);
}

TEST(Gx1, EverySplitOfAStreamYieldsTheSamePackets) {
  std::vector<std::uint8_t> stream;
  for (std::uint16_t t = 0; t < 5; ++t) {
    const auto p = euler_packet(example_state(), t);
    stream.insert(stream.end(), p.begin(), p.end());
  }
  for (std::size_t cut1 = 0; cut1 <= stream.size(); ++cut1) {
    for (std::size_t cut2 = cut1; cut2 <= stream.size(); cut2 += 7) {
      Parser parser;
      std::vector<std::uint16_t> ticks;
      auto sink = [&](const Packet& p, std::size_t) { ticks.push_back(p.ticks()); };
      std::span<const std::uint8_t> all(stream);
      parser.feed(all.first(cut1), sink);
      parser.feed(all.subspan(cut1, cut2 - cut1), sink);
      parser.feed(all.subspan(cut2), sink);
      ASSERT_EQ(ticks, (std::vector<std::uint16_t>{0, 1, 2, 3, 4})) << cut1 << "," << cut2;
      EXPECT_EQ(parser.stats().skipped_bytes, 0u);
    }
  }
}

TEST(Gx1, GarbageAndBadChecksumsAreSkippedAndCounted) {
  std::vector<std::uint8_t> stream;
  // Garbage full of header bytes (0x31, 0x10, 0x28...) that must not become packets.
  const std::uint8_t garbage[] = {0x31, 0x31, 0x10, 0x00, 0x28, 0xFF, 0x0C, 0x0E, 0x31, 0x00, 0x01};
  stream.insert(stream.end(), std::begin(garbage), std::end(garbage));
  auto good = euler_packet(example_state(), 10);
  stream.insert(stream.end(), good.begin(), good.end());
  auto corrupt = euler_packet(example_state(), 11);
  corrupt[7] ^= 0x40;  // one flipped bit in accel x
  stream.insert(stream.end(), corrupt.begin(), corrupt.end());
  auto truncated = euler_packet(example_state(), 12);
  stream.insert(stream.end(), truncated.begin(), truncated.begin() + 9);  // device reset mid-packet
  good = euler_packet(example_state(), 13);
  stream.insert(stream.end(), good.begin(), good.end());
  good = euler_packet(example_state(), 14);
  stream.insert(stream.end(), good.begin(), good.end());

  Parser parser;
  std::vector<std::uint16_t> ticks;
  parser.feed(stream, [&](const Packet& p, std::size_t) {
    EXPECT_EQ(p.command, kCmdEulerAccelRate);
    ticks.push_back(p.ticks());
  });
  EXPECT_EQ(ticks, (std::vector<std::uint16_t>{10, 13, 14}));
  EXPECT_GE(parser.stats().bad_checksum, 2u);
  EXPECT_EQ(parser.stats().packets, 3u);
  EXPECT_EQ(parser.stats().bytes, stream.size());
  // Every byte that is not in a good packet is counted as skipped.
  EXPECT_EQ(parser.stats().skipped_bytes, stream.size() - 3 * 23);
}

TEST(Gx1, AcceptOnlyIgnoresOtherReplies) {
  Parser parser;
  const std::uint8_t only[] = {kCmdEulerAccelRate};
  parser.accept_only(only);
  std::vector<std::uint8_t> stream(7);
  const std::uint16_t w[] = {0x0031, 5};  // its 0x31 byte starts a false candidate
  ASSERT_EQ(encode_reply(kCmdContinuous, w, stream), 7u);
  const auto good = euler_packet(example_state(), 77);
  stream.insert(stream.end(), good.begin(), good.end());
  std::vector<std::uint8_t> commands;
  parser.feed(stream, [&](const Packet& p, std::size_t) { commands.push_back(p.command); });
  EXPECT_EQ(commands, (std::vector<std::uint8_t>{kCmdEulerAccelRate}));
  EXPECT_EQ(parser.stats().skipped_bytes, 7u);
  EXPECT_EQ(parser.stats().bad_checksum, 1u);
}

TEST(Gx1, RandomNoiseNeverCrashesAndRarelyPasses) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> noise(200000);
  for (auto& b : noise) {
    b = static_cast<std::uint8_t>(rng());
  }
  Parser parser;
  parser.feed(noise, [](const Packet&, std::size_t) {});
  EXPECT_EQ(parser.stats().bytes, noise.size());
  // A 16-bit checksum lets about 1 in 65536 candidates through.
  EXPECT_LT(parser.stats().packets, 20u);
}

TEST(Gx1, ParsingDoesNotAllocate) {
  std::vector<std::uint8_t> stream;
  for (std::uint16_t t = 0; t < 100; ++t) {
    const auto p = euler_packet(example_state(), t);
    stream.insert(stream.end(), p.begin(), p.end());
    stream.push_back(0x31);
  }
  Parser parser;
  int n = 0;
  AllocationScope scope;
  parser.feed(stream, [&](const Packet& p, std::size_t) {
    ImuSample s;
    n += to_sample(p, {}, s) ? 1 : 0;
  });
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(n, 100);
}

}  // namespace
}  // namespace deckhand::imu::gx1
