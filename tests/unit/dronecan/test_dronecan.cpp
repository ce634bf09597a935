#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/alloc_counter.h"
#include "dronecan/candump_log.h"
#include "dronecan/dronecan.h"
#include "dronecan/messages.h"
#include "dronecan/node.h"
#include "dronecan/transfer.h"

namespace deckhand::dronecan {
namespace {

std::vector<CanFrame> range_frames(std::uint8_t src, std::uint8_t tid, double range_m,
                                   std::uint8_t sensor_id = 0) {
  RangeMeasurement m;
  m.sensor_id = sensor_id;
  m.reading = RangeReading::kValidRange;
  m.sensor_type = RangeSensorType::kLidar;
  m.range_m = range_m;
  m.field_of_view_rad = 0.1;
  m.timestamp_usec = 987654321;
  m.orientation_defined = true;
  m.beam_pitch_rad = -1.5707963267948966;
  std::uint8_t payload[kRangeMeasurementBytes];
  encode_range_measurement(m, payload);
  std::vector<CanFrame> f(kMaxFramesPerTransfer);
  f.resize(encode_message_transfer({20, kRangeMeasurementId, src}, kRangeMeasurementSignature, tid,
                                   payload, f));
  return f;
}

TEST(DroneCan, CrcCheckValueAndSignatures) {
  const std::string_view check = "123456789";
  std::uint16_t crc = 0xFFFF;
  for (char c : check) {
    crc = crc16_add(crc, static_cast<std::uint8_t>(c));
  }
  EXPECT_EQ(crc, 0x29B1);
  // Computed from the DSDL text; PROTOCOLS.md publishes the same values.
  EXPECT_EQ(kNodeStatusSignature, 0x0F0868D0C1A7C6F1ull);
  EXPECT_EQ(kRangeMeasurementSignature, 0x68FFFE70FC771952ull);
  // One character of the DSDL changes everything (the check is not vacuous).
  EXPECT_NE(data_type_signature("uavcan.protocol.NodeStatus\nsaturated uint32 uptime_sec"),
            kNodeStatusSignature);
}

TEST(DroneCan, IdentifierAndTailLayout) {
  const std::uint32_t id = encode_message_id({16, 341, 42});
  EXPECT_EQ(id, (16u << 24) | (341u << 8) | 42u);
  EXPECT_FALSE(is_service_frame(id));
  const MessageId back = decode_message_id(id);
  EXPECT_EQ(back.priority, 16);
  EXPECT_EQ(back.data_type_id, 341);
  EXPECT_EQ(back.source_node_id, 42);
  EXPECT_EQ(encode_tail({true, true, false, 5}), 0xC5);
  EXPECT_EQ(encode_tail({false, false, true, 31}), 0x3F);
}

TEST(DroneCan, NodeStatusBytesFollowTheDsdlLayout) {
  NodeStatus s{0x01020304, NodeHealth::kWarning, NodeMode::kMaintenance, 5, 0xABCD};
  std::uint8_t b[kNodeStatusBytes];
  ASSERT_EQ(encode_node_status(s, b), 7u);
  // uint32 LE; then health(2) mode(3) sub_mode(3) MSB-first in one byte; uint16 LE.
  const std::vector<std::uint8_t> expected = {0x04, 0x03, 0x02, 0x01, (1 << 6) | (2 << 3) | 5,
                                              0xCD, 0xAB};
  EXPECT_EQ(std::vector<std::uint8_t>(b, b + 7), expected);
  NodeStatus back;
  ASSERT_TRUE(decode_node_status(b, back));
  EXPECT_EQ(back.uptime_sec, s.uptime_sec);
  EXPECT_EQ(back.health, s.health);
  EXPECT_EQ(back.mode, s.mode);
  EXPECT_EQ(back.sub_mode, 5);
  EXPECT_EQ(back.vendor_specific_status_code, 0xABCD);
}

TEST(DroneCan, HalfFloatIsIeeeBinary16) {
  EXPECT_EQ(float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(float_to_half(1.5f), 0x3E00);
  EXPECT_EQ(float_to_half(-2.0f), 0xC000);
  EXPECT_EQ(float_to_half(65504.0f), 0x7BFF);
  EXPECT_EQ(float_to_half(1e6f), 0x7C00);
  EXPECT_EQ(float_to_half(5.9604645e-8f), 0x0001);       // smallest subnormal
  EXPECT_EQ(float_to_half(1.0f + 1.0f / 2048), 0x3C00);  // tie → even
  for (std::uint32_t h = 0; h < 0x10000; ++h) {
    const auto u = static_cast<std::uint16_t>(h);
    const float f = half_to_float(u);
    if (std::isnan(f)) {
      continue;
    }
    ASSERT_EQ(float_to_half(f), u) << std::hex << h;
  }
}

TEST(DroneCan, RangeMeasurementRoundTrip) {
  RangeMeasurement m;
  m.timestamp_usec = 0x00ABCDEF123456ull;
  m.sensor_id = 7;
  m.orientation_defined = true;
  // CoarseOrientation counts are angle × ANGLE_MULTIPLIER (the DSDL constant 4.7746… = 15/π,
  // although its comment says NORM = 12: see docs/links.md), saturated to int5.
  m.beam_roll_rad = 1 / kCoarseAngleMultiplier;
  m.beam_pitch_rad = -8 / kCoarseAngleMultiplier;
  m.beam_yaw_rad = 4.0;  // 19 counts: saturates to 15
  m.field_of_view_rad = 0.25;
  m.sensor_type = RangeSensorType::kSonar;
  m.reading = RangeReading::kTooFar;
  m.range_m = 7.5;
  std::uint8_t b[kRangeMeasurementBytes];
  ASSERT_EQ(encode_range_measurement(m, b), 15u);
  RangeMeasurement back;
  ASSERT_TRUE(decode_range_measurement(b, back));
  EXPECT_EQ(back.timestamp_usec, m.timestamp_usec);
  EXPECT_EQ(back.sensor_id, 7);
  EXPECT_TRUE(back.orientation_defined);
  EXPECT_NEAR(back.beam_roll_rad, 1 / kCoarseAngleMultiplier, 1e-12);
  EXPECT_NEAR(back.beam_pitch_rad, -8 / kCoarseAngleMultiplier, 1e-12);
  EXPECT_NEAR(back.beam_yaw_rad, 15 / kCoarseAngleMultiplier, 1e-12);
  EXPECT_DOUBLE_EQ(back.field_of_view_rad, 0.25);
  EXPECT_EQ(back.sensor_type, RangeSensorType::kSonar);
  EXPECT_EQ(back.reading, RangeReading::kTooFar);
  EXPECT_DOUBLE_EQ(back.range_m, 7.5);
  EXPECT_FALSE(back.valid_for_ekf());
  EXPECT_FALSE(decode_range_measurement(std::span(b, 14), back));
}

TEST(DroneCan, MultiFrameTransferReassembles) {
  const auto frames = range_frames(9, 17, 2.5);
  ASSERT_EQ(frames.size(), 3u);  // 2 CRC + 15 payload = 17 bytes → 7 + 7 + 3
  EXPECT_EQ(frames[0].data[7], 0x80 | 17);
  EXPECT_EQ(frames[1].data[7], 0x20 | 17);
  EXPECT_EQ(frames[2].data[frames[2].len - 1], 0x40 | 17);
  TransferReceiver rx;
  rx.subscribe(kRangeMeasurementId, kRangeMeasurementSignature);
  Transfer t;
  EXPECT_FALSE(rx.accept(frames[0], t));
  EXPECT_FALSE(rx.accept(frames[1], t));
  ASSERT_TRUE(rx.accept(frames[2], t));
  EXPECT_EQ(t.payload.size(), 15u);
  EXPECT_EQ(t.transfer_id, 17);
  EXPECT_EQ(t.id.source_node_id, 9);
  RangeMeasurement m;
  ASSERT_TRUE(decode_range_measurement(t.payload, m));
  EXPECT_DOUBLE_EQ(m.range_m, 2.5);
}

TEST(DroneCan, BrokenTransfersAreRejectedAndCounted) {
  TransferReceiver rx;
  rx.subscribe(kRangeMeasurementId, kRangeMeasurementSignature);
  Transfer t;
  // CRC: one payload bit flipped in the middle frame.
  auto f = range_frames(9, 1, 2.5);
  f[1].data[2] ^= 0x01;
  for (const auto& x : f)
    EXPECT_FALSE(rx.accept(x, t));
  EXPECT_EQ(rx.stats().bad_crc, 1u);
  // A lost middle frame: the last one has the wrong toggle.
  f = range_frames(9, 2, 2.5);
  EXPECT_FALSE(rx.accept(f[0], t));
  EXPECT_FALSE(rx.accept(f[2], t));
  EXPECT_EQ(rx.stats().bad_toggle, 1u);
  // A continuation with nothing started.
  EXPECT_FALSE(rx.accept(f[1], t));
  EXPECT_EQ(rx.stats().missed_start, 1u);
  // Frames from a type nobody subscribed to, and an empty frame.
  CanFrame other = f[0];
  other.id = encode_message_id({20, 1001, 9});
  EXPECT_FALSE(rx.accept(other, t));
  EXPECT_EQ(rx.stats().not_subscribed, 1u);
  CanFrame empty = f[0];
  empty.len = 0;
  EXPECT_FALSE(rx.accept(empty, t));
  EXPECT_EQ(rx.stats().bad_frame, 1u);
  // Two senders interleaved frame by frame both complete.
  const auto a = range_frames(10, 3, 1.0);
  const auto b = range_frames(11, 3, 2.0);
  int done = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    done += rx.accept(a[i], t) ? 1 : 0;
    done += rx.accept(b[i], t) ? 1 : 0;
  }
  EXPECT_EQ(done, 2);
}

TEST(DroneCan, NodePublishesStatusAtOneHertzWithDaemonHealth) {
  CanConfig c;
  c.node_id = 42;
  DroneCanNode node(c, 1'000'000'000);
  CanFrame out[4];
  EXPECT_EQ(node.poll_tx(1'000'000'000, out), 1u);
  NodeStatus s;
  ASSERT_TRUE(decode_node_status(std::span(out[0].data.data(), 7), s));
  EXPECT_EQ(s.mode, NodeMode::kInitialization);  // default state until the daemon says more
  EXPECT_EQ(decode_message_id(out[0].id).data_type_id, kNodeStatusId);
  EXPECT_EQ(decode_message_id(out[0].id).source_node_id, 42);
  EXPECT_EQ(decode_tail(out[0].data[7]).transfer_id, 0);
  EXPECT_EQ(node.poll_tx(1'500'000'000, out), 0u);
  node.set_health({false, true, false, false});
  ASSERT_EQ(node.poll_tx(2'000'000'000, out), 1u);
  ASSERT_TRUE(decode_node_status(std::span(out[0].data.data(), 7), s));
  EXPECT_EQ(s.uptime_sec, 1u);
  EXPECT_EQ(s.mode, NodeMode::kOperational);
  EXPECT_EQ(s.health, NodeHealth::kWarning);  // no vision
  EXPECT_EQ(decode_tail(out[0].data[7]).transfer_id, 1);
  node.set_health({false, true, true, true});
  ASSERT_EQ(node.poll_tx(3'000'000'000, out), 1u);
  ASSERT_TRUE(decode_node_status(std::span(out[0].data.data(), 7), s));
  EXPECT_EQ(s.health, NodeHealth::kCritical);
  EXPECT_EQ(node.stats().status_sent, 3u);
  EXPECT_EQ(node_status_for({false, false, true, false}, 0).health, NodeHealth::kError);
}

TEST(DroneCan, NodeFiltersRangeReadings) {
  CanConfig c;
  c.range_sensor_id = 3;
  DroneCanNode node(c, 0);
  RangeMeasurement m;
  int good = 0;
  for (const auto& f : range_frames(9, 1, 1.25, 3))
    good += node.on_frame(f, m) ? 1 : 0;
  EXPECT_EQ(good, 1);
  EXPECT_DOUBLE_EQ(m.range_m, 1.25);
  EXPECT_EQ(m.source_node_id, 9);
  for (const auto& f : range_frames(9, 2, 1.25, 4))
    good += node.on_frame(f, m) ? 1 : 0;
  EXPECT_EQ(node.stats().range_other_sensor, 1u);
  for (const auto& f : range_frames(9, 3, -1.0, 3))
    good += node.on_frame(f, m) ? 1 : 0;
  EXPECT_EQ(node.stats().range_rejected, 1u);
  EXPECT_EQ(good, 1);
}

TEST(DroneCan, ReceivingDoesNotAllocate) {
  DroneCanNode node(CanConfig{}, 0);
  std::vector<CanFrame> all;
  for (std::uint8_t t = 0; t < 32; ++t) {
    const auto f = range_frames(9, t, 1.0 + t);
    all.insert(all.end(), f.begin(), f.end());
  }
  RangeMeasurement m;
  CanFrame tx[4];
  int n = 0;
  AllocationScope scope;
  for (const auto& f : all)
    n += node.on_frame(f, m) ? 1 : 0;
  node.poll_tx(0, tx);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(n, 32);
}

TEST(CandumpLog, FormatsAndParsesCanUtilsSyntax) {
  CanFrame f;
  f.id = 0x1C0A5A2A;
  f.len = 3;
  f.data = {0x01, 0xAB, 0xFF};
  EXPECT_EQ(format_candump_line(f, 12.5, "vcan0"), "(12.500000) vcan0 1C0A5A2A#01ABFF");
  std::string err;
  auto back = parse_candump_line("(12.500000) vcan0 1C0A5A2A#01ABFF", err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(*back, f);
  EXPECT_EQ(back->t_ns, 12'500'000'000);
  // python-can's writer appends a direction flag; accepted.
  EXPECT_TRUE(parse_candump_line("(1.0) can0 123#00 R", err));
  EXPECT_FALSE(parse_candump_line("(1.0) can0 1C0A5A2A#0", err));
  EXPECT_NE(err.find("odd number"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(1.0) can0 12345#00", err));
  EXPECT_NE(err.find("column 12"), std::string::npos) << err;
  EXPECT_FALSE(parse_candump_line("(1.0) can0 1C0A5A2A#00112233445566778899", err));
  EXPECT_FALSE(parse_candump_line("1.0 can0 123#00", err));
  // Found by fuzz_candump: a stamp beyond int64 nanoseconds was undefined behaviour.
  EXPECT_FALSE(parse_candump_line("(17000000000800.123456) vcan0 14041A2A#00", err));
  EXPECT_NE(err.find("timestamp"), std::string::npos);
  EXPECT_FALSE(parse_candump_line("(1.2.3) vcan0 14041A2A#00", err));
}

}  // namespace
}  // namespace deckhand::dronecan
