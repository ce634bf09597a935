#pragma once
// MAVLink v2 encoder for the messages deckhand sends (PROTOCOLS.md, "MAVLink v2"): HEARTBEAT as
// an onboard computer, LANDING_TARGET, ATTITUDE, LOCAL_POSITION_NED and STATUSTEXT. Frames are
// unsigned; the payload is little-endian in MAVLink's wire order (fields by type size,
// extensions after, in XML order), trailing zero bytes are truncated (at least one byte stays),
// and the checksum is CRC-16/MCRF4XX over bytes 1..end of payload followed by the message's
// CRC_EXTRA.
//
// MavlinkEncoder is thread-bound to the thread that sends (it owns the sequence number); it
// writes into a caller's buffer and never allocates. The free functions are reentrant.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace deckhand::telemetry {

inline constexpr std::size_t kMaxFrameBytes = 10 + 255 + 2;  // header, payload, checksum
inline constexpr std::uint8_t kMagicV2 = 0xFD;

std::uint16_t crc_mcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID, MAV_STATE_*.
struct Heartbeat {
  std::uint32_t custom_mode = 0;  // deckhand: the FlightMode number
  std::uint8_t type = 18;
  std::uint8_t autopilot = 8;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 4;  // MAV_STATE_ACTIVE
  std::uint8_t mavlink_version = 3;
};

enum : std::uint8_t { kMavFrameLocalNed = 1, kMavFrameBodyFrd = 12 };

struct LandingTarget {
  std::uint64_t time_usec = 0;
  float angle_x = 0, angle_y = 0;  // [rad]
  float distance = 0;              // [m]
  float size_x = 0, size_y = 0;    // [rad]
  std::uint8_t target_num = 0;
  std::uint8_t frame = kMavFrameLocalNed;
  float x = 0, y = 0, z = 0;           // [m], in `frame`
  std::array<float, 4> q{1, 0, 0, 0};  // w x y z
  std::uint8_t type = 2;               // LANDING_TARGET_TYPE_VISION_FIDUCIAL
  std::uint8_t position_valid = 0;
};

struct Attitude {
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;                 // [rad]
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // [rad/s]
};

struct LocalPositionNed {
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     // [m]
  float vx = 0, vy = 0, vz = 0;  // [m/s]
};

// MAV_SEVERITY: 0 emergency ... 4 warning, 5 notice, 6 info, 7 debug.
struct StatusText {
  std::uint8_t severity = 6;
  std::array<char, 50> text{};  // not necessarily NUL-terminated when 50 long
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;
  // Copies up to 50 characters.
  static StatusText make(std::uint8_t severity, std::string_view text);
};

// Message ids, payload lengths and CRC_EXTRA bytes (common.xml / minimal.xml).
struct MessageInfo {
  std::uint32_t id;
  std::uint8_t length;
  std::uint8_t crc_extra;
};
inline constexpr MessageInfo kHeartbeat{0, 9, 50};
inline constexpr MessageInfo kAttitude{30, 28, 39};
inline constexpr MessageInfo kLocalPositionNed{32, 28, 185};
inline constexpr MessageInfo kLandingTarget{149, 60, 200};
inline constexpr MessageInfo kStatusText{253, 54, 83};

class MavlinkEncoder {
 public:
  MavlinkEncoder(std::uint8_t system_id, std::uint8_t component_id)
      : sysid_(system_id), compid_(component_id) {}

  // Each writes one frame into `out` and returns its size, or 0 when `out` is too small
  // (kMaxFrameBytes always suffices). The sequence number advances only on success.
  std::size_t encode(const Heartbeat& m, std::span<std::uint8_t> out);
  std::size_t encode(const LandingTarget& m, std::span<std::uint8_t> out);
  std::size_t encode(const Attitude& m, std::span<std::uint8_t> out);
  std::size_t encode(const LocalPositionNed& m, std::span<std::uint8_t> out);
  std::size_t encode(const StatusText& m, std::span<std::uint8_t> out);

  std::uint8_t next_sequence() const noexcept { return seq_; }

 private:
  std::size_t frame(const MessageInfo& info, std::span<const std::uint8_t> payload,
                    std::span<std::uint8_t> out);
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
};

}  // namespace deckhand::telemetry
