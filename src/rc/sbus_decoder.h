#pragma once
// SBUS frames in (the pilot's receiver, PROTOCOLS.md): a byte-stream parser that finds the
// 25-byte frames (0x0F ... 0x00), unpacks the 16 × 11-bit channels and the flags, and
// resynchronises after noise or a torn frame by sliding to the next 0x0F, counting the bytes
// it had to skip. Reentrant per instance; never allocates. Thread-bound to its reader.
#include <array>
#include <cstdint>
#include <span>

#include "rc/sbus_codec.h"

namespace deckhand {

struct SbusChannels {
  std::array<std::uint16_t, kSbusChannels> counts{};
  std::uint8_t flags = 0;
  bool failsafe() const noexcept { return (flags & kSbusFlagFailsafe) != 0; }
  bool frame_lost() const noexcept { return (flags & kSbusFlagFrameLost) != 0; }
  // The pulse width a PPM decoder would see: 880 + counts × 5/8 µs (sbus_codec.h).
  double width_us(int channel) const noexcept {
    return 880.0 + 0.625 * counts[static_cast<std::size_t>(channel)];
  }
};

struct SbusDecoderStats {
  std::uint64_t frames = 0;
  std::uint64_t skipped_bytes = 0;  // bytes discarded while looking for a frame
  std::uint64_t bad_footers = 0;    // a 0x0F whose 25th byte was not 0x00
  std::uint64_t failsafe_frames = 0;
  std::uint64_t lost_frames = 0;  // the receiver's "frame lost" flag
};

// Unpacks one frame (no header or footer check).
SbusChannels decode_sbus(const SbusFrame& frame) noexcept;

class SbusDecoder {
 public:
  // Feeds bytes; calls on_frame(const SbusChannels&) for every complete frame.
  template <typename F>
  void feed(std::span<const std::uint8_t> bytes, F&& on_frame) {
    for (const std::uint8_t b : bytes) {
      if (fill_ == 0 && b != kSbusHeader) {
        ++stats_.skipped_bytes;
        continue;
      }
      buf_[fill_++] = b;
      if (fill_ < kSbusFrameBytes) {
        continue;
      }
      if (buf_[kSbusFrameBytes - 1] == kSbusFooter) {
        const SbusChannels c = decode_sbus(buf_);
        ++stats_.frames;
        stats_.failsafe_frames += c.failsafe() ? 1 : 0;
        stats_.lost_frames += c.frame_lost() ? 1 : 0;
        fill_ = 0;
        on_frame(c);
      } else {
        ++stats_.bad_footers;
        resync();
      }
    }
  }
  const SbusDecoderStats& stats() const noexcept { return stats_; }

 private:
  // The frame that failed may still hold the start of the next one: restart at its next 0x0F.
  void resync() noexcept;

  SbusFrame buf_{};
  std::size_t fill_ = 0;
  SbusDecoderStats stats_;
};

}  // namespace deckhand
