#pragma once
// MAVLink v2 encoder and decoder helpers for the messages of telemetry/mavlink_messages.h
// (PROTOCOLS.md, "MAVLink v2"). Frames are unsigned; the payload is little-endian in MAVLink's
// wire order (fields by type size, extensions after, in XML order), trailing zero bytes are
// truncated (at least one byte stays), and the checksum is CRC-16/MCRF4XX over bytes 1..end of
// payload followed by the message's CRC_EXTRA.
//
// MavlinkEncoder is thread-bound to the thread that sends (it owns the sequence number); it
// writes into a caller's buffer and never allocates. The free functions are reentrant.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

#include "telemetry/mavlink_messages.h"

namespace deckhand::telemetry {

inline constexpr std::size_t kMaxFrameBytes = 10 + 255 + 2;  // header, payload, checksum
inline constexpr std::uint8_t kMagicV2 = 0xFD;

std::uint16_t crc_mcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0xFFFF);

// Little-endian field writer over a fixed payload buffer (the value's bytes in LE order, so the
// result does not depend on the host's byte order).
class PayloadWriter {
 public:
  void u8(std::size_t at, std::uint8_t v) { b_[at] = v; }
  void i8(std::size_t at, std::int8_t v) { b_[at] = static_cast<std::uint8_t>(v); }
  void u16(std::size_t at, std::uint16_t v) { le(at, v, 2); }
  void i16(std::size_t at, std::int16_t v) { le(at, static_cast<std::uint16_t>(v), 2); }
  void u32(std::size_t at, std::uint32_t v) { le(at, v, 4); }
  void i32(std::size_t at, std::int32_t v) { le(at, static_cast<std::uint32_t>(v), 4); }
  void u64(std::size_t at, std::uint64_t v) { le(at, v, 8); }
  void i64(std::size_t at, std::int64_t v) { le(at, static_cast<std::uint64_t>(v), 8); }
  void f32(std::size_t at, float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    le(at, bits, 4);
  }
  template <std::size_t N>
  void chars(std::size_t at, const std::array<char, N>& s) {
    for (std::size_t i = 0; i < N; ++i) {
      b_[at + i] = static_cast<std::uint8_t>(s[i]);
    }
  }
  std::span<const std::uint8_t> first(std::size_t n) const { return {b_.data(), n}; }

 private:
  void le(std::size_t at, std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) {
      b_[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
    }
  }
  std::array<std::uint8_t, 255> b_{};
};

// Little-endian field reader over a zero-filled payload of at least the message's full length
// (what MavlinkParser hands over).
class PayloadReader {
 public:
  explicit PayloadReader(std::span<const std::uint8_t> payload) : b_(payload) {}
  void u8(std::size_t at, std::uint8_t& v) const { v = b_[at]; }
  void i8(std::size_t at, std::int8_t& v) const { v = static_cast<std::int8_t>(b_[at]); }
  void u16(std::size_t at, std::uint16_t& v) const { v = static_cast<std::uint16_t>(le(at, 2)); }
  void i16(std::size_t at, std::int16_t& v) const { v = static_cast<std::int16_t>(le(at, 2)); }
  void u32(std::size_t at, std::uint32_t& v) const { v = static_cast<std::uint32_t>(le(at, 4)); }
  void i32(std::size_t at, std::int32_t& v) const { v = static_cast<std::int32_t>(le(at, 4)); }
  void u64(std::size_t at, std::uint64_t& v) const { v = le(at, 8); }
  void i64(std::size_t at, std::int64_t& v) const { v = static_cast<std::int64_t>(le(at, 8)); }
  void f32(std::size_t at, float& v) const {
    const auto bits = static_cast<std::uint32_t>(le(at, 4));
    std::memcpy(&v, &bits, sizeof v);
  }
  template <std::size_t N>
  void chars(std::size_t at, std::array<char, N>& s) const {
    for (std::size_t i = 0; i < N; ++i) {
      s[i] = static_cast<char>(b_[at + i]);
    }
  }

 private:
  std::uint64_t le(std::size_t at, int n) const {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) {
      v |= static_cast<std::uint64_t>(b_[at + static_cast<std::size_t>(i)]) << (8 * i);
    }
    return v;
  }
  std::span<const std::uint8_t> b_;
};

class MavlinkEncoder {
 public:
  MavlinkEncoder(std::uint8_t system_id, std::uint8_t component_id)
      : sysid_(system_id), compid_(component_id) {}

  // Writes one frame of `m` into `out` and returns its size, or 0 when `out` is too small
  // (kMaxFrameBytes always suffices). The sequence number advances only on success.
  template <class M>
  std::size_t encode(const M& m, std::span<std::uint8_t> out) {
    return encode_as(M::kInfo, m, out);
  }
  // The same layout under another id (SCALED_IMU2/3 share SCALED_IMU's).
  template <class M>
  std::size_t encode_as(const MessageInfo& info, const M& m, std::span<std::uint8_t> out) {
    PayloadWriter w;
    M copy = m;
    copy.fields(w);
    return frame(info, w.first(info.length), out);
  }

  std::uint8_t next_sequence() const noexcept { return seq_; }
  std::uint8_t system_id() const noexcept { return sysid_; }
  std::uint8_t component_id() const noexcept { return compid_; }

 private:
  std::size_t frame(const MessageInfo& info, std::span<const std::uint8_t> payload,
                    std::span<std::uint8_t> out);
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
};

}  // namespace deckhand::telemetry
