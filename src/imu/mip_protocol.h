#pragma once
// MicroStrain MIP protocol (3DM-GX3 from firmware 2.0, GX4, GX5, CV5/CV7; PROTOCOLS.md), both
// sides: the host's parser, set-up commands and data decoder, and the device's replies and
// data packets for the test emulator and the simulator.
//
//   75 65 | descriptor set | payload length | fields... | Fletcher a, b
//   field: length (incl. itself and the descriptor) | descriptor | data (big-endian, IEEE-754)
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "imu/big_endian.h"
#include "imu/imu_sample.h"

namespace deckhand::imu::mip {

inline constexpr std::uint8_t kSync1 = 0x75;
inline constexpr std::uint8_t kSync2 = 0x65;
inline constexpr std::size_t kHeaderBytes = 4;
inline constexpr std::size_t kMaxPacketBytes = kHeaderBytes + 255 + 2;

// Descriptor sets.
inline constexpr std::uint8_t kSetBase = 0x01;
inline constexpr std::uint8_t kSet3dm = 0x0C;
inline constexpr std::uint8_t kSetImuData = 0x80;
// Base commands (set 0x01).
inline constexpr std::uint8_t kCmdPing = 0x01;
inline constexpr std::uint8_t kCmdSetIdle = 0x02;
inline constexpr std::uint8_t kCmdResume = 0x06;
// 3DM commands (set 0x0C).
inline constexpr std::uint8_t kCmdGetImuBaseRate = 0x06;
inline constexpr std::uint8_t kCmdImuMessageFormat = 0x08;
// Reply fields.
inline constexpr std::uint8_t kFieldAckNack = 0xF1;
inline constexpr std::uint8_t kFieldImuBaseRate = 0x83;
// IMU data fields (set 0x80).
inline constexpr std::uint8_t kFieldScaledAccel = 0x04;  // 3 floats, g
inline constexpr std::uint8_t kFieldScaledGyro = 0x05;   // 3 floats, rad/s
inline constexpr std::uint8_t kFieldScaledMag = 0x06;    // 3 floats, gauss
inline constexpr std::uint8_t kFieldQuaternion = 0x0A;   // 4 floats, w x y z
inline constexpr std::uint8_t kFieldEuler = 0x0C;        // 3 floats, roll pitch yaw, rad (3-2-1)
inline constexpr std::uint8_t kFieldInternalTimestamp = 0x0E;  // uint32 ticks
// GX3-class internal timestamp: 16 µs per tick (62.5 kHz) — *check* per model; configurable.
inline constexpr double kDefaultTickPeriod_s = 16e-6;

struct Fletcher {
  std::uint8_t a = 0;
  std::uint8_t b = 0;
};
Fletcher fletcher(std::span<const std::uint8_t> bytes) noexcept;

struct Field {
  std::uint8_t descriptor = 0;
  std::span<const std::uint8_t> data;  // without the length and descriptor bytes
};

// A packet with a good checksum and a consistent field layout. Its bytes live in the parser and
// are valid only during the callback.
struct Packet {
  std::uint8_t descriptor_set = 0;
  std::span<const std::uint8_t> payload;
  std::span<const std::uint8_t> bytes;  // the whole packet, sync to checksum

  template <typename Fn>
  void for_each_field(Fn&& fn) const {
    std::size_t pos = 0;
    while (pos + 2 <= payload.size()) {
      const std::size_t len = payload[pos];
      fn(Field{payload[pos + 1], payload.subspan(pos + 2, len - 2)});
      pos += len;
    }
  }
};
// Fields must tile the payload exactly, each at least 2 bytes long.
bool fields_consistent(std::span<const std::uint8_t> payload) noexcept;

struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t packets = 0;
  std::uint64_t skipped_bytes = 0;     // outside any packet, or dropped while resynchronising
  std::uint64_t bad_checksum = 0;      // candidate packets whose Fletcher bytes did not match
  std::uint64_t bad_field_layout = 0;  // good checksum, but fields do not tile the payload
};

// Incremental byte-stream parser: any split, resynchronises on the next 0x75 after a bad
// candidate. Never allocates. Reentrant; one instance per stream (thread-bound).
class Parser {
 public:
  // Candidates must carry one of these descriptor sets (a false 0x75 0x65 in the data then
  // rarely holds the stream back); default: base, 3DM and IMU data.
  Parser() noexcept;
  void accept_sets(std::span<const std::uint8_t> sets) noexcept;

  template <typename Fn>
  void feed(std::span<const std::uint8_t> data, Fn&& on_packet) {
    for (std::size_t i = 0; i < data.size(); ++i) {
      ++stats_.bytes;
      if (len_ == 0 && data[i] != kSync1) {
        ++stats_.skipped_bytes;
        continue;
      }
      buf_[len_++] = data[i];
      while (len_ > 0) {
        const Step s = step();
        if (s == Step::kNeedMore) {
          break;
        }
        if (s == Step::kPacket) {
          ++stats_.packets;
          on_packet(packet_, i + 1);
          drop(packet_.bytes.size());
        }
      }
    }
  }
  void reset() noexcept { len_ = 0; }
  const ParserStats& stats() const noexcept { return stats_; }

 private:
  enum class Step { kNeedMore, kPacket, kRejected };
  Step step() noexcept;
  void drop(std::size_t n) noexcept;
  void resync() noexcept;

  std::array<bool, 256> sets_{};
  std::array<std::uint8_t, kMaxPacketBytes> buf_{};
  std::size_t len_ = 0;
  Packet packet_;
  ParserStats stats_;
};

// ---- decoding IMU data (set 0x80) ----
struct DecodeStats {
  std::uint64_t samples = 0;
  std::uint64_t bad_field_length = 0;  // a known field with the wrong size
  std::uint64_t non_finite = 0;        // NaN/Inf in a field: the whole sample is rejected
  std::uint64_t unknown_fields = 0;    // skipped, not an error (devices add fields)
  std::uint64_t incomplete = 0;        // no accel or no gyro in the packet
};
struct DecodedData {
  ImuSample sample;
  bool has_ticks = false;
  std::uint32_t ticks = 0;
};
// Fills `out` from an IMU data packet. Accel and gyro are required; Euler is preferred over the
// quaternion for attitude. Returns false (and counts why) when the packet cannot be a sample.
// Reentrant.
bool decode_imu_data(const Packet& p, DecodedData& out, DecodeStats& stats) noexcept;

// ---- building packets (both sides) ----
class PacketBuilder {
 public:
  explicit PacketBuilder(std::uint8_t descriptor_set) noexcept;
  // False (and the packet unchanged) when the field does not fit.
  bool add_field(std::uint8_t descriptor, std::span<const std::uint8_t> data) noexcept;
  bool add_floats(std::uint8_t descriptor, std::span<const float> values) noexcept;
  // Appends the checksum; the returned bytes stay valid while the builder lives.
  std::span<const std::uint8_t> finish() noexcept;

 private:
  std::array<std::uint8_t, kMaxPacketBytes> buf_{};
  std::size_t len_ = kHeaderBytes;
};

// Host commands. Each returns the packet's length written into `out` (0 if `out` is short).
using Buffer = std::array<std::uint8_t, kMaxPacketBytes>;
std::size_t encode_command(std::uint8_t set, std::uint8_t command,
                           std::span<const std::uint8_t> args,
                           std::span<std::uint8_t> out) noexcept;
inline std::size_t encode_ping(std::span<std::uint8_t> out) noexcept {
  return encode_command(kSetBase, kCmdPing, {}, out);
}
inline std::size_t encode_set_idle(std::span<std::uint8_t> out) noexcept {
  return encode_command(kSetBase, kCmdSetIdle, {}, out);
}
inline std::size_t encode_resume(std::span<std::uint8_t> out) noexcept {
  return encode_command(kSetBase, kCmdResume, {}, out);
}
inline std::size_t encode_get_imu_base_rate(std::span<std::uint8_t> out) noexcept {
  return encode_command(kSet3dm, kCmdGetImuBaseRate, {}, out);
}
struct FormatEntry {
  std::uint8_t descriptor = 0;
  std::uint16_t decimation = 1;
};
// IMU message format, function 1 (use new settings).
std::size_t encode_imu_message_format(std::span<const FormatEntry> entries,
                                      std::span<std::uint8_t> out) noexcept;

// Finds the ACK/NACK field for `command` in a reply; returns the error code (0 = ACK) or -1.
int ack_code(const Packet& reply, std::uint8_t command) noexcept;
// The base rate in a "get IMU base rate" reply, or 0.
std::uint16_t imu_base_rate(const Packet& reply) noexcept;

// Device side.
std::size_t encode_ack(std::uint8_t set, std::uint8_t command, std::uint8_t error,
                       std::span<std::uint8_t> out) noexcept;
std::size_t encode_base_rate_reply(std::uint16_t rate_hz, std::span<std::uint8_t> out) noexcept;
struct DeviceData {
  Vec3 accel_B_m_s2 = Vec3::Zero();
  Vec3 gyro_B_rad_s = Vec3::Zero();
  EulerZyx attitude_NB;
  std::uint32_t ticks = 0;
};
// An IMU data packet with the fields listed in `format`, in that order.
std::size_t encode_imu_data(const DeviceData& d, std::span<const FormatEntry> format,
                            std::span<std::uint8_t> out) noexcept;

}  // namespace deckhand::imu::mip
