#pragma once
// MicroStrain 3DM-GX1 serial protocol (PROTOCOLS.md), both sides: the host's parser and
// converter, and the device's encoder used by the test emulator and the simulator.
//
// The host sends 1- or 3-byte commands without checksum; every reply is fixed-length, starts
// with the command byte and ends with a checksum: (command byte + Σ big-endian 16-bit words)
// mod 65536, sent big-endian. The last word before the checksum is the device timer.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "imu/big_endian.h"
#include "imu/imu_sample.h"

namespace deckhand::imu::gx1 {

inline constexpr std::uint8_t kCmdQuaternionVectors = 0x0C;  // 31 bytes
inline constexpr std::uint8_t kCmdEuler = 0x0E;              // 11 bytes
inline constexpr std::uint8_t kCmdContinuous = 0x10;         // 7 bytes (acknowledgement)
inline constexpr std::uint8_t kCmdReadEeprom = 0x28;         // 7 bytes
inline constexpr std::uint8_t kCmdEulerAccelRate = 0x31;     // 23 bytes

inline constexpr std::uint16_t kEepromGyroGainScale = 130;
inline constexpr std::uint16_t kEepromAccelGainScale = 230;
inline constexpr std::uint16_t kEepromMagGainScale = 232;

inline constexpr std::size_t kMaxReplyBytes = 31;
inline constexpr double kDefaultTickPeriod_s = 6.5536e-3;

// Reply length for a command byte, 0 for one this codec does not know.
constexpr std::size_t reply_length(std::uint8_t command) noexcept {
  switch (command) {
    case kCmdQuaternionVectors: return 31;
    case kCmdEuler: return 11;
    case kCmdContinuous: return 7;
    case kCmdReadEeprom: return 7;
    case kCmdEulerAccelRate: return 23;
    default: return 0;
  }
}

// Checksum over a reply without its last two bytes.
std::uint16_t checksum(std::span<const std::uint8_t> reply_head) noexcept;

// A reply with a good checksum, its words still raw. Value type.
struct Packet {
  std::uint8_t command = 0;
  std::uint8_t word_count = 0;  // words between the header byte and the checksum
  std::array<std::uint16_t, (kMaxReplyBytes - 3) / 2> words{};
  std::int16_t signed_word(std::size_t i) const noexcept {
    return static_cast<std::int16_t>(words[i]);
  }
  std::uint16_t ticks() const noexcept { return words[word_count - 1u]; }
};

struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t packets = 0;
  std::uint64_t skipped_bytes = 0;  // not a known/accepted header byte while hunting for one
  std::uint64_t bad_checksum = 0;   // candidate packets rejected (resynchronised after)
};

// Incremental byte-stream parser: feed it whatever read() returned, in any split; it scans for a
// header byte, collects the reply's fixed length, checks the checksum and, on a mismatch, drops
// the header byte and rescans the collected bytes (a true header may sit inside a false
// candidate). Never allocates. Reentrant; one instance per stream (thread-bound).
class Parser {
 public:
  Parser() noexcept;
  // Only these commands start a candidate (others count as skipped bytes); default: all known.
  void accept_only(std::span<const std::uint8_t> commands) noexcept;
  void reset() noexcept { len_ = 0; }

  // Calls on_packet(const Packet&, std::size_t end) for each good reply; `end` is the index in
  // `data` just past the reply's last byte (for arrival timestamps).
  template <typename Fn>
  void feed(std::span<const std::uint8_t> data, Fn&& on_packet) {
    for (std::size_t i = 0; i < data.size(); ++i) {
      ++stats_.bytes;
      if (len_ == 0) {
        need_ = lengths_[data[i]];
        if (need_ == 0) {
          ++stats_.skipped_bytes;
          continue;
        }
      }
      buf_[len_++] = data[i];
      while (len_ != 0 && len_ >= need_) {
        if (check()) {
          ++stats_.packets;
          on_packet(packet_, i + 1);
          consume(need_);
        } else {
          ++stats_.bad_checksum;
          resync();
        }
      }
    }
  }
  const ParserStats& stats() const noexcept { return stats_; }

 private:
  bool check() noexcept;
  void consume(std::size_t n) noexcept;
  void resync() noexcept;

  std::array<std::uint8_t, 256> lengths_{};
  std::array<std::uint8_t, kMaxReplyBytes> buf_{};
  std::size_t len_ = 0;
  std::size_t need_ = 0;
  Packet packet_;
  ParserStats stats_;
};

// Gain scales read from the device's EEPROM at start-up (PROTOCOLS.md: one unit showed 8500 and
// 7000 — *check* on each unit, hence read, never assumed).
struct Gains {
  double accel_gain_scale = 8500.0;
  double gyro_gain_scale = 7000.0;
  double mag_gain_scale = 2000.0;
};

// Converts a 0x31, 0x0C or 0x0E reply into SI units in body FRD (the GX1's own frames are
// FRD body and NED-like earth, so no axis change). Returns false for other commands.
// t_ns / t_arrival_ns / device_ticks are left to the caller. Reentrant.
bool to_sample(const Packet& p, const Gains& gains, ImuSample& out) noexcept;

// ---- host commands ----
inline constexpr std::array<std::uint8_t, 3> start_continuous(std::uint8_t command) noexcept {
  return {kCmdContinuous, 0x00, command};
}
inline constexpr std::array<std::uint8_t, 3> stop_continuous() noexcept {
  return {kCmdContinuous, 0x00, 0x00};
}
inline constexpr std::array<std::uint8_t, 3> read_eeprom(std::uint16_t address) noexcept {
  return {kCmdReadEeprom, static_cast<std::uint8_t>(address >> 8),
          static_cast<std::uint8_t>(address)};
}

// ---- device side (emulator, simulator) ----
// Writes header, words (big-endian) and checksum; returns the reply length, 0 if `out` is short
// or the word count does not match the command.
std::size_t encode_reply(std::uint8_t command, std::span<const std::uint16_t> words,
                         std::span<std::uint8_t> out) noexcept;

// Physical values to raw words, rounded and saturated as the device would.
struct DeviceState {
  EulerZyx attitude_NB;
  Vec3 accel_B_m_s2 = Vec3::Zero();
  Vec3 gyro_B_rad_s = Vec3::Zero();
  Vec3 mag_B_gauss = Vec3::Zero();
};
std::size_t encode_euler_accel_rate(const DeviceState& s, const Gains& g, std::uint16_t ticks,
                                    std::span<std::uint8_t> out) noexcept;
std::size_t encode_quaternion_vectors(const DeviceState& s, const Gains& g, std::uint16_t ticks,
                                      std::span<std::uint8_t> out) noexcept;

}  // namespace deckhand::imu::gx1
