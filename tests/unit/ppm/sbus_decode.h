#pragma once
// Independent SBUS channel decoder for the tests: reads the 176-bit field bit by bit, LSB of
// byte 1 first, as the frame definition states it (no shared code with rc/sbus_codec).
#include <array>
#include <cstdint>

namespace deckhand::test {

inline std::array<int, 16> sbus_channels(const std::uint8_t* frame) {
  std::array<int, 16> ch{};
  for (int c = 0; c < 16; ++c) {
    int v = 0;
    for (int b = 0; b < 11; ++b) {
      const int bit = c * 11 + b;
      if ((frame[1 + bit / 8] >> (bit % 8)) & 1) {
        v |= 1 << b;
      }
    }
    ch[static_cast<std::size_t>(c)] = v;
  }
  return ch;
}

}  // namespace deckhand::test
