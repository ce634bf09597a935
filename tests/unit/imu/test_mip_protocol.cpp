#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/alloc_counter.h"
#include "imu/mip_protocol.h"

namespace deckhand::imu::mip {
namespace {

const FormatEntry kFormat[] = {{kFieldScaledAccel, 1},
                               {kFieldScaledGyro, 1},
                               {kFieldQuaternion, 1},
                               {kFieldEuler, 1},
                               {kFieldInternalTimestamp, 1}};

std::vector<std::uint8_t> data_packet(std::uint32_t ticks) {
  DeviceData d;
  d.accel_B_m_s2 = Vec3(0.1, 0.2, -9.80665);
  d.gyro_B_rad_s = Vec3(-0.01, 0.02, 0.5);
  d.attitude_NB = {0.1, -0.2, 3.0};
  d.ticks = ticks;
  std::vector<std::uint8_t> out(kMaxPacketBytes);
  out.resize(encode_imu_data(d, kFormat, out));
  return out;
}

TEST(Mip, PingMatchesThePublishedBytes) {
  Buffer b;
  const std::size_t n = encode_ping(b);
  EXPECT_EQ(std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)),
            (std::vector<std::uint8_t>{0x75, 0x65, 0x01, 0x02, 0x02, 0x01, 0xE0, 0xC6}));
}

TEST(Mip, FloatsAreBigEndianIeee754) {
  PacketBuilder b(kSetImuData);
  const float v[] = {1.0f, -2.0f};
  ASSERT_TRUE(b.add_floats(0x04, v));
  const auto p = b.finish();
  // 75 65 80 0A | 0A 04 3F800000 C0000000 | a b
  ASSERT_EQ(p.size(), 16u);
  EXPECT_EQ(p[3], 0x0A);
  EXPECT_EQ(p[4], 0x0A);
  EXPECT_EQ(p[6], 0x3F);
  EXPECT_EQ(p[7], 0x80);
  EXPECT_EQ(p[10], 0xC0);
  EXPECT_EQ(p[11], 0x00);
}

TEST(Mip, DataRoundTrip) {
  const auto bytes = data_packet(123456);
  Parser parser;
  DecodeStats stats;
  int n = 0;
  parser.feed(bytes, [&](const Packet& p, std::size_t end) {
    EXPECT_EQ(end, bytes.size());
    DecodedData d;
    ASSERT_TRUE(decode_imu_data(p, d, stats));
    EXPECT_TRUE(d.has_ticks);
    EXPECT_EQ(d.ticks, 123456u);
    EXPECT_NEAR(d.sample.accel_B_m_s2.z(), -9.80665, 1e-5);
    EXPECT_NEAR(d.sample.gyro_B_rad_s.z(), 0.5, 1e-7);
    ASSERT_TRUE(d.sample.has_attitude);
    EXPECT_NEAR(d.sample.attitude_NB.yaw_rad, 3.0, 1e-6);
    EXPECT_NEAR(d.sample.attitude_NB.pitch_rad, -0.2, 1e-6);
    ++n;
  });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(stats.samples, 1u);
}

TEST(Mip, QuaternionAloneGivesTheAttitude) {
  const FormatEntry fmt[] = {{kFieldScaledAccel, 1}, {kFieldScaledGyro, 1}, {kFieldQuaternion, 1}};
  DeviceData d;
  d.attitude_NB = {0.3, 0.2, -2.5};
  Buffer b;
  const std::size_t n = encode_imu_data(d, fmt, b);
  Parser parser;
  DecodeStats stats;
  DecodedData out;
  parser.feed(std::span(b.data(), n),
              [&](const Packet& p, std::size_t) { ASSERT_TRUE(decode_imu_data(p, out, stats)); });
  ASSERT_TRUE(out.sample.has_attitude);
  EXPECT_FALSE(out.has_ticks);
  EXPECT_NEAR(out.sample.attitude_NB.roll_rad, 0.3, 1e-6);
  EXPECT_NEAR(out.sample.attitude_NB.yaw_rad, -2.5, 1e-6);
}

TEST(Mip, EverySplitYieldsTheSamePackets) {
  std::vector<std::uint8_t> stream;
  for (std::uint32_t t = 0; t < 3; ++t) {
    const auto p = data_packet(t);
    stream.insert(stream.end(), p.begin(), p.end());
  }
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    Parser parser;
    std::vector<std::uint32_t> ticks;
    DecodeStats stats;
    auto sink = [&](const Packet& p, std::size_t) {
      DecodedData d;
      if (decode_imu_data(p, d, stats)) {
        ticks.push_back(d.ticks);
      }
    };
    parser.feed(std::span(stream).first(cut), sink);
    parser.feed(std::span(stream).subspan(cut), sink);
    ASSERT_EQ(ticks, (std::vector<std::uint32_t>{0, 1, 2})) << cut;
  }
}

TEST(Mip, ResynchronisesAfterGarbageAndBadChecksums) {
  std::vector<std::uint8_t> stream = {0x75, 0x75, 0x65, 0x80, 0xFF, 0x00, 0x75, 0x01};
  auto good = data_packet(1);
  stream.insert(stream.end(), good.begin(), good.end());
  auto bad = data_packet(2);
  bad[20] ^= 0x01;
  stream.insert(stream.end(), bad.begin(), bad.end());
  // Right checksum, broken layout: a field claims more bytes than the payload holds.
  PacketBuilder pb(kSetImuData);
  const std::uint8_t junk[] = {1, 2, 3};
  pb.add_field(0x04, junk);
  Buffer layout;
  auto lp = pb.finish();
  std::copy(lp.begin(), lp.end(), layout.begin());
  layout[4] = 0x09;  // field length beyond the payload
  const Fletcher f = fletcher(std::span(layout.data(), lp.size() - 2));
  layout[lp.size() - 2] = f.a;
  layout[lp.size() - 1] = f.b;
  stream.insert(stream.end(), layout.begin(),
                layout.begin() + static_cast<std::ptrdiff_t>(lp.size()));
  for (std::uint32_t t = 3; t < 8; ++t) {
    good = data_packet(t);
    stream.insert(stream.end(), good.begin(), good.end());
  }

  Parser parser;
  DecodeStats stats;
  std::vector<std::uint32_t> ticks;
  parser.feed(stream, [&](const Packet& p, std::size_t) {
    DecodedData d;
    if (decode_imu_data(p, d, stats)) {
      ticks.push_back(d.ticks);
    }
  });
  // The false header "75 65 80 FF" holds back what follows until 261 bytes are in; then its
  // checksum fails and the rescan finds every real packet inside.
  EXPECT_EQ(ticks, (std::vector<std::uint32_t>{1, 3, 4, 5, 6, 7}));
  EXPECT_GE(parser.stats().bad_checksum, 2u);
  EXPECT_EQ(parser.stats().bad_field_layout, 1u);
  EXPECT_EQ(parser.stats().skipped_bytes, stream.size() - 6 * good.size());
}

TEST(Mip, UnknownDescriptorSetsDoNotStartACandidate) {
  // 75 65 33 ...: set 0x33 is not one the host expects, so the next real packet is not held back.
  std::vector<std::uint8_t> stream = {0x75, 0x65, 0x33, 0xF0};
  const auto good = data_packet(9);
  stream.insert(stream.end(), good.begin(), good.end());
  Parser parser;
  int n = 0;
  parser.feed(stream, [&](const Packet&, std::size_t) { ++n; });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(parser.stats().skipped_bytes, 4u);
}

TEST(Mip, NonFiniteValuesRejectTheSample) {
  PacketBuilder b(kSetImuData);
  const float accel[] = {0.0f, std::numeric_limits<float>::quiet_NaN(), -1.0f};
  const float gyro[] = {0.0f, 0.0f, 0.0f};
  b.add_floats(kFieldScaledAccel, accel);
  b.add_floats(kFieldScaledGyro, gyro);
  const auto bytes = b.finish();
  Parser parser;
  DecodeStats stats;
  bool decoded = true;
  parser.feed(bytes, [&](const Packet& p, std::size_t) {
    DecodedData d;
    decoded = decode_imu_data(p, d, stats);
  });
  EXPECT_FALSE(decoded);
  EXPECT_EQ(stats.non_finite, 1u);
  EXPECT_EQ(stats.samples, 0u);
}

TEST(Mip, AckAndBaseRateReplies) {
  Buffer b;
  std::size_t n = encode_ack(kSetBase, kCmdSetIdle, 0, b);
  Parser parser;
  int code = -2;
  parser.feed(std::span(b.data(), n), [&](const Packet& p, std::size_t) {
    code = ack_code(p, kCmdSetIdle);
    EXPECT_EQ(ack_code(p, kCmdPing), -1);
  });
  EXPECT_EQ(code, 0);
  n = encode_base_rate_reply(1000, b);
  std::uint16_t rate = 0;
  parser.feed(std::span(b.data(), n), [&](const Packet& p, std::size_t) {
    EXPECT_EQ(ack_code(p, kCmdGetImuBaseRate), 0);
    rate = imu_base_rate(p);
  });
  EXPECT_EQ(rate, 1000);
}

TEST(Mip, MessageFormatCommandLayout) {
  const FormatEntry e[] = {{kFieldScaledAccel, 10}, {kFieldScaledGyro, 10}};
  Buffer b;
  const std::size_t n = encode_imu_message_format(e, b);
  // 75 65 0C 0A | 0A 08 01 02 04 00 0A 05 00 0A | a b
  ASSERT_EQ(n, 16u);
  const std::vector<std::uint8_t> head(b.begin(), b.begin() + 14);
  EXPECT_EQ(head, (std::vector<std::uint8_t>{0x75, 0x65, 0x0C, 0x0A, 0x0A, 0x08, 0x01, 0x02, 0x04,
                                             0x00, 0x0A, 0x05, 0x00, 0x0A}));
}

TEST(Mip, ParsingDoesNotAllocate) {
  std::vector<std::uint8_t> stream;
  for (std::uint32_t t = 0; t < 100; ++t) {
    const auto p = data_packet(t);
    stream.insert(stream.end(), p.begin(), p.end());
    stream.push_back(0x75);
  }
  Parser parser;
  DecodeStats stats;
  int n = 0;
  AllocationScope scope;
  parser.feed(stream, [&](const Packet& p, std::size_t) {
    DecodedData d;
    n += decode_imu_data(p, d, stats) ? 1 : 0;
  });
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(n, 100);
}

}  // namespace
}  // namespace deckhand::imu::mip
