#include "rc/sbus_decoder.h"

namespace deckhand {

SbusChannels decode_sbus(const SbusFrame& frame) noexcept {
  SbusChannels c;
  std::uint32_t acc = 0;
  int bits = 0;
  std::size_t pos = 1;
  for (int i = 0; i < kSbusChannels; ++i) {
    while (bits < 11) {
      acc |= static_cast<std::uint32_t>(frame[pos++]) << bits;
      bits += 8;
    }
    c.counts[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(acc & 0x7FFu);
    acc >>= 11;
    bits -= 11;
  }
  c.flags = static_cast<std::uint8_t>(frame[23] & 0x0Fu);
  return c;
}

void SbusDecoder::resync() noexcept {
  std::size_t start = 1;
  while (start < kSbusFrameBytes && buf_[start] != kSbusHeader) {
    ++start;
  }
  stats_.skipped_bytes += start;
  fill_ = kSbusFrameBytes - start;
  for (std::size_t i = 0; i < fill_; ++i) {
    buf_[i] = buf_[start + i];
  }
}

}  // namespace deckhand
