#pragma once
// MAVLink frame parser (PROTOCOLS.md, "MAVLink v2"): bytes in arbitrary pieces → checked frames.
// Reads MAVLink 2 (0xFD) and, for links that still start in it, MAVLink 1 (0xFE). A frame is
// passed on only when its message is known (message_info() has its CRC_EXTRA and length) and its
// checksum holds; the payload is handed over zero-filled to the message's full length (MAVLink 2
// truncates trailing zeros), so decoders read every field at its fixed offset. Signed frames
// (incompat flag 0x01) are accepted with their 13-byte signature skipped and counted: signing is
// off by default and deckhand does not verify signatures. A frame with any other incompat flag
// cannot be read and is dropped.
//
// Resynchronisation: after a bad checksum, or a frame of a message it does not know (no
// CRC_EXTRA to check it with, so nothing proves it a frame), the parser rescans from the byte
// after the start, so one corrupted byte costs at most one frame and a false start hides none:
// the reference C library skips unknown frames whole, which lets a false magic byte with a large
// length swallow the good frames behind it. A false start waits for at most its own length
// (< 280 bytes) of further input before it is rejected.
//
// Thread-bound to the thread that feeds it (the link's reader); feed() never allocates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "telemetry/mavlink.h"

namespace deckhand::telemetry {

inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::size_t kSignatureBytes = 13;
inline constexpr std::size_t kMaxWireFrameBytes = 10 + 255 + 2 + kSignatureBytes;

// The messages deckhand knows (reads or sends); nullptr for any other id.
const MessageInfo* message_info(std::uint32_t msgid) noexcept;

struct Frame {
  std::uint8_t version = 2;  // 1 or 2
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::uint8_t wire_length = 0;  // payload bytes on the wire (before zero-fill)
  bool is_signed = false;
  // At least the message's full length, zero-filled past wire_length. Valid only during the
  // callback (it points into the parser).
  std::span<const std::uint8_t> payload;
};

struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;         // passed on
  std::uint64_t crc_errors = 0;     // framed, known message, checksum wrong
  std::uint64_t unknown = 0;        // framed, message not known (skipped whole)
  std::uint64_t bad_flags = 0;      // MAVLink 2 incompat flags other than signing
  std::uint64_t signed_frames = 0;  // accepted, signature not checked
  std::uint64_t skipped_bytes = 0;  // not part of any passed-on or unknown frame
};

class MavlinkParser {
 public:
  // Calls on_frame(const Frame&) for every good frame, in order.
  template <typename Fn>
  void feed(std::span<const std::uint8_t> bytes, Fn&& on_frame) {
    stats_.bytes += bytes.size();
    while (!bytes.empty()) {
      const std::size_t room = buf_.size() - n_;
      const std::size_t take = bytes.size() < room ? bytes.size() : room;
      std::memcpy(buf_.data() + n_, bytes.data(), take);
      n_ += take;
      bytes = bytes.subspan(take);
      for (;;) {
        const Step s = step();
        if (s == Step::kNeedMore) {
          break;
        }
        if (s == Step::kFrame) {
          on_frame(static_cast<const Frame&>(frame_));
          consume(frame_total_);
        }
      }
    }
  }

  const ParserStats& stats() const noexcept { return stats_; }
  // Bytes held back waiting for the rest of a frame.
  std::size_t pending() const noexcept { return n_; }
  void reset() noexcept { n_ = 0; }

 private:
  enum class Step : std::uint8_t { kNeedMore, kFrame, kAgain };
  Step step() noexcept;
  void consume(std::size_t n) noexcept;
  void drop_one() noexcept;

  std::array<std::uint8_t, 2 * kMaxWireFrameBytes> buf_{};
  std::size_t n_ = 0;
  std::array<std::uint8_t, 256> payload_{};  // zero-filled copy handed to the callback
  Frame frame_;
  std::size_t frame_total_ = 0;
  ParserStats stats_;
};

}  // namespace deckhand::telemetry
