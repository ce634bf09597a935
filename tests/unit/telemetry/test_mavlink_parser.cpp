// The MAVLink parser and decoder: every message deckhand knows round-trips through the encoder
// and the parser field by field, in any split of the byte stream, through noise, corruption,
// MAVLink 1 and signed frames; the real-time path does not allocate.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "core/alloc_counter.h"
#include "telemetry/mavlink.h"
#include "telemetry/mavlink_decode.h"
#include "telemetry/mavlink_parser.h"

namespace deckhand::telemetry {
namespace {

std::vector<std::uint8_t> frame_of(MavlinkEncoder& enc, const auto& m) {
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const std::size_t n = enc.encode(m, buf);
  return {buf.begin(), buf.begin() + static_cast<long>(n)};
}

std::vector<Message> parse_all(std::span<const std::uint8_t> bytes, std::size_t step,
                               MavlinkParser& p) {
  std::vector<Message> out;
  for (std::size_t pos = 0; pos < bytes.size(); pos += step) {
    const std::size_t n = std::min(step, bytes.size() - pos);
    p.feed(bytes.subspan(pos, n), [&](const Frame& f) { out.push_back(decode(f)); });
  }
  return out;
}

SimState sample_sim() {
  SimState s;
  s.q1 = 0.99f;
  s.q2 = 0.01f;
  s.q3 = -0.02f;
  s.q4 = 0.1f;
  s.roll = 0.02f;
  s.pitch = -0.03f;
  s.yaw = 6.1f;
  s.xacc = 0.1f;
  s.zacc = -9.8f;
  s.xgyro = 0.001f;
  s.lat = -35.36f;
  s.lon = 149.16f;
  s.alt = 584.5f;
  s.vn = 0.5f;
  s.vd = -0.25f;
  s.lat_int = -353632610;
  s.lon_int = 1491652300;
  return s;
}

TEST(MavlinkParser, EveryKnownMessageRoundTripsInAnySplit) {
  MavlinkEncoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  auto add = [&](const auto& m) {
    const auto f = frame_of(enc, m);
    stream.insert(stream.end(), f.begin(), f.end());
  };
  Heartbeat hb;
  hb.custom_mode = 9;
  hb.type = 2;
  hb.autopilot = 3;
  hb.base_mode = 217;
  add(hb);
  SysStatus sys;
  sys.voltage_battery = 12600;
  sys.current_battery = -1;
  sys.battery_remaining = 87;
  sys.errors_count = {1, 2, 3, 4};
  sys.sensors_health_extended = 7;
  add(sys);
  Attitude att;
  att.time_boot_ms = 123456;
  att.roll = 0.1f;
  att.yawspeed = -0.2f;
  add(att);
  AttitudeQuaternion aq;
  aq.q1 = 0.7f;
  aq.q4 = 0.7f;
  aq.repr_offset_q = {1, 0, 0, 0};
  add(aq);
  HighresImu hi;
  hi.time_usec = 9'876'543'210ULL;
  hi.zacc = -9.81f;
  hi.xgyro = 0.01f;
  hi.fields_updated = 0x1FFF;
  hi.id = 1;
  add(hi);
  ScaledImu si;
  si.time_boot_ms = 42;
  si.zacc = -1000;
  si.xgyro = -5;
  si.temperature = 2512;
  add(si);
  add(LocalPositionNed{.time_boot_ms = 5, .x = 1.5f, .y = -2.5f, .z = -3.0f, .vx = 0.1f});
  GlobalPositionInt gp;
  gp.lat = -353632610;
  gp.lon = 1491652300;
  gp.relative_alt = 1500;
  gp.hdg = 35300;
  add(gp);
  DistanceSensor ds;
  ds.current_distance = 150;
  ds.orientation = 25;
  ds.quaternion = {1, 0, 0, 0};
  ds.signal_quality = 90;
  add(ds);
  EkfStatusReport ekf;
  ekf.flags = 0x33F;
  ekf.pos_horiz_variance = 0.01f;
  add(ekf);
  add(StatusText::make(6, "EKF3 IMU0 is using GPS"));
  add(sample_sim());
  CommandAck ack;
  ack.command = 400;
  ack.result = 4;
  add(ack);
  add(Timesync{.tc1 = 0, .ts1 = 1'234'567'890'123LL, .target_system = 1, .target_component = 1});
  add(ExtendedSysState{.vtol_state = 0, .landed_state = 4});

  for (std::size_t step : {std::size_t{1}, std::size_t{3}, std::size_t{17}, stream.size()}) {
    MavlinkParser p;
    const std::vector<Message> got = parse_all(stream, step, p);
    ASSERT_EQ(got.size(), 15u) << "step " << step;
    EXPECT_EQ(p.stats().crc_errors, 0u);
    EXPECT_EQ(p.stats().skipped_bytes, 0u);
    EXPECT_EQ(std::get<Heartbeat>(got[0]).base_mode, 217);
    EXPECT_EQ(std::get<Heartbeat>(got[0]).custom_mode, 9u);
    EXPECT_EQ(std::get<SysStatus>(got[1]).current_battery, -1);
    EXPECT_EQ(std::get<SysStatus>(got[1]).errors_count[3], 4);
    EXPECT_EQ(std::get<SysStatus>(got[1]).sensors_health_extended, 7u);
    EXPECT_EQ(std::get<Attitude>(got[2]).time_boot_ms, 123456u);
    EXPECT_FLOAT_EQ(std::get<Attitude>(got[2]).yawspeed, -0.2f);
    EXPECT_FLOAT_EQ(std::get<AttitudeQuaternion>(got[3]).q4, 0.7f);
    EXPECT_EQ(std::get<HighresImu>(got[4]).time_usec, 9'876'543'210ULL);
    EXPECT_FLOAT_EQ(std::get<HighresImu>(got[4]).zacc, -9.81f);
    EXPECT_EQ(std::get<HighresImu>(got[4]).id, 1);
    EXPECT_EQ(std::get<ScaledImu>(got[5]).zacc, -1000);
    EXPECT_EQ(std::get<ScaledImu>(got[5]).temperature, 2512);
    EXPECT_FLOAT_EQ(std::get<LocalPositionNed>(got[6]).y, -2.5f);
    EXPECT_EQ(std::get<GlobalPositionInt>(got[7]).lat, -353632610);
    EXPECT_EQ(std::get<GlobalPositionInt>(got[7]).hdg, 35300);
    EXPECT_EQ(std::get<DistanceSensor>(got[8]).signal_quality, 90);
    EXPECT_EQ(std::get<EkfStatusReport>(got[9]).flags, 0x33F);
    EXPECT_EQ(std::get<StatusText>(got[10]).view(), "EKF3 IMU0 is using GPS");
    const SimState& sim = std::get<SimState>(got[11]);
    EXPECT_EQ(sim.lat_int, -353632610);
    EXPECT_EQ(sim.lon_int, 1491652300);
    EXPECT_FLOAT_EQ(sim.yaw, 6.1f);
    EXPECT_FLOAT_EQ(sim.vd, -0.25f);
    EXPECT_EQ(std::get<CommandAck>(got[12]).result, 4);
    EXPECT_EQ(std::get<Timesync>(got[13]).ts1, 1'234'567'890'123LL);
    EXPECT_EQ(std::get<ExtendedSysState>(got[14]).landed_state, 4);
  }
}

TEST(MavlinkParser, ScaledImuInstancesKeepTheirNumber) {
  MavlinkEncoder enc(1, 1);
  ScaledImu s;
  s.xacc = 3;
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  std::vector<std::uint8_t> stream;
  for (const MessageInfo& info : {ScaledImu::kInfo, kScaledImu2, kScaledImu3}) {
    const std::size_t n = enc.encode_as(info, s, buf);
    stream.insert(stream.end(), buf.begin(), buf.begin() + static_cast<long>(n));
  }
  MavlinkParser p;
  const auto got = parse_all(stream, 5, p);
  ASSERT_EQ(got.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(std::get<ScaledImu>(got[static_cast<std::size_t>(i)]).instance, i);
    EXPECT_EQ(std::get<ScaledImu>(got[static_cast<std::size_t>(i)]).xacc, 3);
  }
}

TEST(MavlinkParser, ResynchronisesAfterNoiseAndCorruption) {
  MavlinkEncoder enc(1, 1);
  Attitude a;
  a.time_boot_ms = 7;
  const auto good = frame_of(enc, a);
  std::vector<std::uint8_t> stream = {0x00, 0xFD, 0x03, 0xFE};  // junk with false starts
  stream.insert(stream.end(), good.begin(), good.end());
  auto bad = frame_of(enc, a);
  bad[12] ^= 0x40;  // payload corrupted: checksum fails
  stream.insert(stream.end(), bad.begin(), bad.end());
  const auto second = frame_of(enc, a);
  stream.insert(stream.end(), second.begin(), second.end());
  // A live link keeps streaming: the false starts' lengths (the 0xFE above claims 253 bytes)
  // are waited out, then rejected, and nothing behind them is lost.
  stream.insert(stream.end(), 300, 0x00);
  MavlinkParser p;
  const auto got = parse_all(stream, 7, p);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(std::get<Attitude>(got[1]).time_boot_ms, 7u);
  EXPECT_GE(p.stats().crc_errors, 1u);
  EXPECT_EQ(p.stats().bytes, stream.size());
}

TEST(MavlinkParser, UnknownMessagesAreRescannedNotTrusted) {
  std::vector<std::uint8_t> unknown = {
      0xFD, 3, 0,    0,    0,    1,    1,   0x39,
      0x30, 0, 0xFD, 0xFD, 0xFD, 0x12, 0x34};  // id 12345, payload of magic bytes
  MavlinkEncoder enc(1, 1);
  const auto hb = frame_of(enc, Heartbeat{});
  unknown.insert(unknown.end(), hb.begin(), hb.end());
  MavlinkParser p;
  const auto got = parse_all(unknown, 4, p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Heartbeat>(got[0]));
  EXPECT_GE(p.stats().unknown, 1u);
}

TEST(MavlinkParser, ReadsMavlink1AndSignedFrames) {
  // MAVLink 1 HEARTBEAT: FE len seq sys comp id payload crc (same CRC_EXTRA).
  std::vector<std::uint8_t> v1 = {0xFE, 9, 5, 1, 1, 0, 4, 0, 0, 0, 2, 3, 81, 3, 3};
  std::uint16_t crc = crc_mcrf4xx({v1.data() + 1, 5 + 9});
  const std::uint8_t extra = 50;
  crc = crc_mcrf4xx({&extra, 1}, crc);
  v1.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  v1.push_back(static_cast<std::uint8_t>(crc >> 8));
  MavlinkEncoder enc(1, 1);
  auto s = frame_of(enc, Heartbeat{});
  s[2] = 0x01;  // signed: recompute the checksum, append a 13-byte signature
  const std::size_t len = s[1];
  std::uint16_t c2 = crc_mcrf4xx({s.data() + 1, 9 + len});
  c2 = crc_mcrf4xx({&extra, 1}, c2);
  s[10 + len] = static_cast<std::uint8_t>(c2 & 0xFF);
  s[11 + len] = static_cast<std::uint8_t>(c2 >> 8);
  s.insert(s.end(), 13, 0xAB);
  std::vector<std::uint8_t> stream = v1;
  stream.insert(stream.end(), s.begin(), s.end());
  stream.insert(stream.end(), v1.begin(), v1.end());
  MavlinkParser p;
  std::vector<int> versions;
  std::vector<bool> signs;
  p.feed(stream, [&](const Frame& f) {
    versions.push_back(f.version);
    signs.push_back(f.is_signed);
    EXPECT_TRUE(std::holds_alternative<Heartbeat>(decode(f)));
  });
  ASSERT_EQ(versions.size(), 3u);
  EXPECT_EQ(versions[0], 1);
  EXPECT_EQ(versions[1], 2);
  EXPECT_TRUE(signs[1]);
  EXPECT_EQ(p.stats().signed_frames, 1u);
}

TEST(MavlinkParser, TruncatedPayloadsAreZeroFilled) {
  MavlinkEncoder enc(1, 1);
  SimState s;  // all zero but the quaternion's w: truncated to 4 bytes on the wire
  const auto f = frame_of(enc, s);
  EXPECT_EQ(f[1], 4);
  MavlinkParser p;
  const auto got = parse_all(f, 2, p);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_FLOAT_EQ(std::get<SimState>(got[0]).q1, 1.0f);
  EXPECT_EQ(std::get<SimState>(got[0]).lat_int, 0);
}

TEST(MavlinkParser, FeedingAndDecodingDoNotAllocate) {
  MavlinkEncoder enc(1, 1);
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 20; ++i) {
    const auto a = frame_of(enc, sample_sim());
    stream.insert(stream.end(), a.begin(), a.end());
    stream.push_back(0x55);  // noise between frames
  }
  MavlinkParser p;
  std::size_t n = 0;
  AllocationScope scope;
  for (std::size_t pos = 0; pos < stream.size(); pos += 13) {
    const std::size_t k = std::min<std::size_t>(13, stream.size() - pos);
    p.feed(std::span<const std::uint8_t>(stream.data() + pos, k),
           [&](const Frame& f) { n += std::holds_alternative<SimState>(decode(f)) ? 1 : 0; });
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(n, 20u);
}

}  // namespace
}  // namespace deckhand::telemetry
