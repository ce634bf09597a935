#include "telemetry/mavlink.h"

#include <algorithm>
#include <cstring>

namespace deckhand::telemetry {

namespace {

// Little-endian writer over a fixed payload buffer (memcpy of the value's bytes in LE order,
// so the result does not depend on the host's byte order).
class Payload {
 public:
  void u8(std::size_t at, std::uint8_t v) { b_[at] = v; }
  void u16(std::size_t at, std::uint16_t v) {
    for (int i = 0; i < 2; ++i)
      b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void u32(std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void u64(std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      b_[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void f32(std::size_t at, float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u32(at, bits);
  }
  std::span<const std::uint8_t> first(std::size_t n) const { return {b_.data(), n}; }

 private:
  std::array<std::uint8_t, 255> b_{};
};

}  // namespace

std::uint16_t crc_mcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) {
    std::uint8_t tmp = b ^ static_cast<std::uint8_t>(crc & 0xFF);
    tmp ^= static_cast<std::uint8_t>(tmp << 4);
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

StatusText StatusText::make(std::uint8_t severity, std::string_view text) {
  StatusText s;
  s.severity = severity;
  const std::size_t n = std::min(text.size(), s.text.size());
  std::copy_n(text.data(), n, s.text.data());
  return s;
}

std::size_t MavlinkEncoder::frame(const MessageInfo& info, std::span<const std::uint8_t> payload,
                                  std::span<std::uint8_t> out) {
  // Trailing-zero truncation (MAVLink 2): the receiver zero-fills; one byte always stays.
  std::size_t len = payload.size();
  while (len > 1 && payload[len - 1] == 0) {
    --len;
  }
  const std::size_t total = 10 + len + 2;
  if (out.size() < total) {
    return 0;
  }
  out[0] = kMagicV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat flags: unsigned
  out[3] = 0;  // compat flags
  out[4] = seq_;
  out[5] = sysid_;
  out[6] = compid_;
  out[7] = static_cast<std::uint8_t>(info.id & 0xFF);
  out[8] = static_cast<std::uint8_t>((info.id >> 8) & 0xFF);
  out[9] = static_cast<std::uint8_t>((info.id >> 16) & 0xFF);
  std::copy_n(payload.data(), len, out.data() + 10);
  std::uint16_t crc = crc_mcrf4xx(out.subspan(1, 9 + len));
  const std::uint8_t extra = info.crc_extra;
  crc = crc_mcrf4xx(std::span<const std::uint8_t>(&extra, 1), crc);
  out[10 + len] = static_cast<std::uint8_t>(crc & 0xFF);
  out[11 + len] = static_cast<std::uint8_t>(crc >> 8);
  ++seq_;
  return total;
}

std::size_t MavlinkEncoder::encode(const Heartbeat& m, std::span<std::uint8_t> out) {
  Payload p;
  p.u32(0, m.custom_mode);
  p.u8(4, m.type);
  p.u8(5, m.autopilot);
  p.u8(6, m.base_mode);
  p.u8(7, m.system_status);
  p.u8(8, m.mavlink_version);
  return frame(kHeartbeat, p.first(kHeartbeat.length), out);
}

std::size_t MavlinkEncoder::encode(const LandingTarget& m, std::span<std::uint8_t> out) {
  Payload p;
  p.u64(0, m.time_usec);
  p.f32(8, m.angle_x);
  p.f32(12, m.angle_y);
  p.f32(16, m.distance);
  p.f32(20, m.size_x);
  p.f32(24, m.size_y);
  p.u8(28, m.target_num);
  p.u8(29, m.frame);
  p.f32(30, m.x);
  p.f32(34, m.y);
  p.f32(38, m.z);
  for (std::size_t i = 0; i < 4; ++i) {
    p.f32(42 + 4 * i, m.q[i]);
  }
  p.u8(58, m.type);
  p.u8(59, m.position_valid);
  return frame(kLandingTarget, p.first(kLandingTarget.length), out);
}

std::size_t MavlinkEncoder::encode(const Attitude& m, std::span<std::uint8_t> out) {
  Payload p;
  p.u32(0, m.time_boot_ms);
  p.f32(4, m.roll);
  p.f32(8, m.pitch);
  p.f32(12, m.yaw);
  p.f32(16, m.rollspeed);
  p.f32(20, m.pitchspeed);
  p.f32(24, m.yawspeed);
  return frame(kAttitude, p.first(kAttitude.length), out);
}

std::size_t MavlinkEncoder::encode(const LocalPositionNed& m, std::span<std::uint8_t> out) {
  Payload p;
  p.u32(0, m.time_boot_ms);
  p.f32(4, m.x);
  p.f32(8, m.y);
  p.f32(12, m.z);
  p.f32(16, m.vx);
  p.f32(20, m.vy);
  p.f32(24, m.vz);
  return frame(kLocalPositionNed, p.first(kLocalPositionNed.length), out);
}

std::size_t MavlinkEncoder::encode(const StatusText& m, std::span<std::uint8_t> out) {
  Payload p;
  p.u8(0, m.severity);
  for (std::size_t i = 0; i < m.text.size(); ++i) {
    p.u8(1 + i, static_cast<std::uint8_t>(m.text[i]));
  }
  p.u16(51, m.id);
  p.u8(53, m.chunk_seq);
  return frame(kStatusText, p.first(kStatusText.length), out);
}

}  // namespace deckhand::telemetry
