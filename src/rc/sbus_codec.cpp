#include "rc/sbus_codec.h"

#include <algorithm>

namespace deckhand {

std::uint16_t sbus_counts_from_ns(std::int32_t width_ns) noexcept {
  // counts = (width_us - 880) × 8/5 = (width_ns - 880000) / 625, rounded to nearest.
  const std::int64_t num = static_cast<std::int64_t>(width_ns) - 880'000;
  std::int64_t counts = num >= 0 ? (num + 312) / 625 : -((-num + 312) / 625);
  counts = std::clamp<std::int64_t>(counts, 0, 2047);
  return static_cast<std::uint16_t>(counts);
}

void encode_sbus(const ChannelFrame& frame, std::uint8_t flags, SbusFrame& out) noexcept {
  out.fill(0);
  out[0] = kSbusHeader;
  // Channel i occupies bits 11i .. 11i+10 of bytes 1..22, least significant bit first.
  std::uint32_t acc = 0;
  int bits = 0;
  std::size_t pos = 1;
  for (int i = 0; i < kSbusChannels; ++i) {
    const std::uint16_t v = i < frame.count
                                ? sbus_counts_from_ns(frame.width_ns[static_cast<std::size_t>(i)])
                                : std::uint16_t{992};
    acc |= static_cast<std::uint32_t>(v & 0x7FFu) << bits;
    bits += 11;
    while (bits >= 8) {
      out[pos++] = static_cast<std::uint8_t>(acc & 0xFFu);
      acc >>= 8;
      bits -= 8;
    }
  }
  out[23] = static_cast<std::uint8_t>(flags & 0x0Fu);
  out[24] = kSbusFooter;
}

}  // namespace deckhand
