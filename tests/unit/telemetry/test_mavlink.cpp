#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/alloc_counter.h"
#include "telemetry/mavlink.h"
#include "telemetry/nav_messages.h"

namespace deckhand::telemetry {
namespace {

TEST(Mavlink, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc_mcrf4xx({reinterpret_cast<const std::uint8_t*>(s), 9}), 0x6F91);
}

TEST(Mavlink, HeartbeatFrameLayout) {
  MavlinkEncoder enc(7, 191);
  Heartbeat hb;
  hb.custom_mode = 0x01020304;
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const std::size_t n = enc.encode(hb, buf);
  ASSERT_EQ(n, 10u + 9u + 2u);
  const std::uint8_t head[] = {0xFD, 9, 0, 0, 0, 7, 191, 0, 0, 0, 4, 3, 2, 1, 18, 8, 0, 4, 3};
  EXPECT_EQ(std::memcmp(buf.data(), head, sizeof head), 0);
  std::uint16_t crc = crc_mcrf4xx({buf.data() + 1, 9 + 9});
  const std::uint8_t extra = 50;
  crc = crc_mcrf4xx({&extra, 1}, crc);
  EXPECT_EQ(buf[19], crc & 0xFF);
  EXPECT_EQ(buf[20], crc >> 8);
  EXPECT_EQ(enc.next_sequence(), 1);
}

TEST(Mavlink, TrailingZerosAreTruncatedToAtLeastOneByte) {
  MavlinkEncoder enc(1, 191);
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  LandingTarget lt;  // q = (1,0,0,0): the last non-zero byte is q[0]'s
  lt.time_usec = 5;
  lt.q = {1, 0, 0, 0};
  lt.type = 0;
  lt.position_valid = 0;
  EXPECT_EQ(enc.encode(lt, buf), 12u + 46u);  // 1.0f = 00 00 80 3F at offset 42
  EXPECT_EQ(buf[1], 46);
  Attitude zero;
  EXPECT_EQ(enc.encode(zero, buf), 12u + 1u);
  EXPECT_EQ(buf[1], 1);
  std::array<std::uint8_t, 12> small{};
  EXPECT_EQ(enc.encode(zero, small), 0u);  // too small: nothing written, sequence kept
  EXPECT_EQ(enc.next_sequence(), 2);
}

est::NavState sample_nav() {
  est::NavState n;
  n.status = est::NavStatus::kTracking;
  n.p_TB = Vec3(0.1, -0.2, -0.8);
  n.v_T = Vec3(0.01, 0.02, -0.03);
  n.attitude = {deg_to_rad(3.0), deg_to_rad(-2.0), deg_to_rad(30.0)};
  n.R_TB = rotation_from_euler(n.attitude);
  n.omega_B = Vec3(0.01, -0.02, 0.03);
  return n;
}

TEST(NavMessages, ArduPilotFormPointsAtTheTarget) {
  TelemetryConfig c;
  const est::NavState nav = sample_nav();
  const LandingTarget m = landing_target_ardupilot(nav, c, 123);
  EXPECT_EQ(m.frame, kMavFrameBodyFrd);
  EXPECT_GT(m.distance, 0.0f);
  EXPECT_NEAR(m.distance, nav.p_TB.norm(), 1e-6);
  // AC_PrecLand: los_body = (-tan(angle_y), tan(angle_x), 1) must point at the target.
  const Vec3 los(-std::tan(m.angle_y), std::tan(m.angle_x), 1.0);
  const Vec3 t_B = nav.R_TB.transpose() * (-nav.p_TB);
  EXPECT_LT((los.normalized() - t_B.normalized()).norm(), 1e-6);
  EXPECT_NEAR(m.x, t_B(0), 1e-6);
  EXPECT_EQ(m.position_valid, 1);
}

TEST(NavMessages, Px4FormIsTheTargetInLocalNed) {
  TelemetryConfig c;
  c.target_heading_rad = kPi / 2;  // target's x axis points east
  const est::NavState nav = sample_nav();
  const Vec3 vehicle(10.0, 20.0, -3.0);
  const LandingTarget m = landing_target_px4(nav, c, 1, vehicle);
  EXPECT_EQ(m.frame, kMavFrameLocalNed);
  EXPECT_EQ(m.position_valid, 1);
  // Vehicle at (0.1, -0.2) in T; T rotated 90°: the target is at vehicle + Rz(90°)(-p).
  EXPECT_NEAR(m.x, 10.0 - 0.2, 1e-5);
  EXPECT_NEAR(m.y, 20.0 - 0.1, 1e-5);
  EXPECT_NEAR(m.z, -3.0 + 0.8, 1e-5);
}

// Writes a packet file and its expected decoding for tests/unit/telemetry/node.
std::string fnum(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

TEST(Mavlink, WritePacketsForNodeMavlink) {
  MavlinkEncoder enc(42, 191);
  std::vector<std::uint8_t> file;
  std::string json = "[\n";
  bool first = true;
  auto add = [&](const char* name, const MessageInfo& info, std::size_t n,
                 const std::array<std::uint8_t, kMaxFrameBytes>& buf, const std::string& fields,
                 const std::string& floats) {
    ASSERT_GT(n, 0u);
    file.insert(file.end(), buf.begin(), buf.begin() + static_cast<long>(n));
    const unsigned crc = buf[n - 2] | (buf[n - 1] << 8);
    json += std::string(first ? "" : ",\n") + "{\"name\":\"" + name +
            "\",\"msgid\":" + std::to_string(info.id) + ",\"seq\":" + std::to_string(buf[4]) +
            ",\"sysid\":42,\"compid\":191,\"wire_length\":" + std::to_string(buf[1]) +
            ",\"full_length\":" + std::to_string(info.length) +
            ",\"crc_extra\":" + std::to_string(info.crc_extra) + ",\"crc\":" + std::to_string(crc) +
            ",\"fields\":{" + fields + "},\"float_fields\":[" + floats + "]}";
    first = false;
  };
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  {
    Heartbeat hb;
    hb.custom_mode = 4;  // HOVER
    add("HEARTBEAT", kHeartbeat, enc.encode(hb, buf), buf,
        "\"customMode\":4,\"type\":18,\"autopilot\":8,\"baseMode\":0,\"systemStatus\":4,"
        "\"mavlinkVersion\":3",
        "");
  }
  const est::NavState nav = sample_nav();
  TelemetryConfig c;
  auto lt_fields = [&](const LandingTarget& m) {
    return "\"timeUsec\":" + std::to_string(m.time_usec) + ",\"angleX\":" + fnum(m.angle_x) +
           ",\"angleY\":" + fnum(m.angle_y) + ",\"distance\":" + fnum(m.distance) +
           ",\"sizeX\":" + fnum(m.size_x) + ",\"sizeY\":" + fnum(m.size_y) +
           ",\"targetNum\":" + std::to_string(m.target_num) +
           ",\"frame\":" + std::to_string(m.frame) + ",\"x\":" + fnum(m.x) + ",\"y\":" + fnum(m.y) +
           ",\"z\":" + fnum(m.z) + ",\"q\":[" + fnum(m.q[0]) + "," + fnum(m.q[1]) + "," +
           fnum(m.q[2]) + "," + fnum(m.q[3]) + "],\"type\":" + std::to_string(m.type) +
           ",\"positionValid\":" + std::to_string(m.position_valid);
  };
  const std::string lt_floats =
      "\"angleX\",\"angleY\",\"distance\",\"sizeX\",\"sizeY\",\"x\",\"y\",\"z\"";
  {
    const LandingTarget m = landing_target_ardupilot(nav, c, 1'234'567'890'123ULL);
    add("LANDING_TARGET ardupilot", kLandingTarget, enc.encode(m, buf), buf, lt_fields(m),
        lt_floats);
  }
  {
    const LandingTarget m = landing_target_px4(nav, c, 99, Vec3(1.0, 2.0, -3.0));
    add("LANDING_TARGET px4", kLandingTarget, enc.encode(m, buf), buf, lt_fields(m), lt_floats);
  }
  {
    LandingTarget m;  // truncated: extensions all zero except q[0]
    m.time_usec = 77;
    m.distance = 1.5f;
    m.type = 0;
    const std::size_t n = enc.encode(m, buf);
    EXPECT_LT(buf[1], kLandingTarget.length);
    add("LANDING_TARGET truncated", kLandingTarget, n, buf, lt_fields(m), lt_floats);
  }
  {
    const Attitude m = attitude_message(nav, 123456);
    add("ATTITUDE", kAttitude, enc.encode(m, buf), buf,
        "\"timeBootMs\":123456,\"roll\":" + fnum(m.roll) + ",\"pitch\":" + fnum(m.pitch) +
            ",\"yaw\":" + fnum(m.yaw) + ",\"rollspeed\":" + fnum(m.rollspeed) +
            ",\"pitchspeed\":" + fnum(m.pitchspeed) + ",\"yawspeed\":" + fnum(m.yawspeed),
        "\"roll\",\"pitch\",\"yaw\",\"rollspeed\",\"pitchspeed\",\"yawspeed\"");
  }
  {
    Attitude zero;  // all-zero payload: one byte on the wire
    add("ATTITUDE zero", kAttitude, enc.encode(zero, buf), buf,
        "\"timeBootMs\":0,\"roll\":0,\"yawspeed\":0", "\"roll\",\"yawspeed\"");
  }
  {
    const LocalPositionNed m = local_position_message(nav, c, 654321);
    add("LOCAL_POSITION_NED", kLocalPositionNed, enc.encode(m, buf), buf,
        "\"timeBootMs\":654321,\"x\":" + fnum(m.x) + ",\"y\":" + fnum(m.y) + ",\"z\":" + fnum(m.z) +
            ",\"vx\":" + fnum(m.vx) + ",\"vy\":" + fnum(m.vy) + ",\"vz\":" + fnum(m.vz),
        "\"x\",\"y\",\"z\",\"vx\",\"vy\",\"vz\"");
  }
  {
    StatusText m = StatusText::make(5, "deckhand: HOVER -> DESCEND (land requested)");
    add("STATUSTEXT", kStatusText, enc.encode(m, buf), buf,
        "\"severity\":5,\"text\":\"deckhand: HOVER -> DESCEND (land requested)\",\"id\":0,"
        "\"chunkSeq\":0",
        "");
  }
  {
    StatusText m = StatusText::make(4, std::string(50, 'x'));  // full 50 bytes, no NUL
    m.id = 513;
    m.chunk_seq = 2;
    add("STATUSTEXT full", kStatusText, enc.encode(m, buf), buf,
        "\"severity\":4,\"text\":\"" + std::string(50, 'x') + "\",\"id\":513,\"chunkSeq\":2", "");
  }
  json += "\n]\n";
  const std::string dir = DECKHAND_BINARY_DIR "/tests/unit/telemetry/";
  std::FILE* f = std::fopen((dir + "mavlink_packets.bin").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(file.data(), 1, file.size(), f), file.size());
  std::fclose(f);
  f = std::fopen((dir + "mavlink_packets.json").c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(json.c_str(), f);
  std::fclose(f);
}

TEST(Mavlink, EncodingDoesNotAllocate) {
  MavlinkEncoder enc(1, 191);
  std::array<std::uint8_t, kMaxFrameBytes> buf{};
  const est::NavState nav = sample_nav();
  const TelemetryConfig c;
  AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    enc.encode(landing_target_ardupilot(nav, c, 1), buf);
    enc.encode(attitude_message(nav, 1), buf);
    enc.encode(local_position_message(nav, c, 1), buf);
    enc.encode(Heartbeat{}, buf);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace deckhand::telemetry
