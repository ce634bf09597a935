#pragma once
// SBUS frames (PROTOCOLS.md: 100000 baud 8E2, inverted line, 25 bytes: 0x0F, 16 × 11-bit
// channels little-endian bit-packed, flags, 0x00). Counts map to pulse widths as
// width_us = 880 + counts × 5/8, the scaling of the common flight-controller SBUS decoders,
// which puts 172 → 987.5 µs, 992 → 1500 µs and 1811 → 2011.9 µs, i.e. PROTOCOLS' 988–2012.
// Reentrant; never allocates.
#include <array>
#include <cstdint>

#include "rc/channel_frame.h"

namespace deckhand {

inline constexpr std::size_t kSbusFrameBytes = 25;
inline constexpr int kSbusChannels = 16;
inline constexpr std::uint8_t kSbusHeader = 0x0F;
inline constexpr std::uint8_t kSbusFooter = 0x00;
inline constexpr std::uint8_t kSbusFlagCh17 = 0x01;
inline constexpr std::uint8_t kSbusFlagCh18 = 0x02;
inline constexpr std::uint8_t kSbusFlagFrameLost = 0x04;
inline constexpr std::uint8_t kSbusFlagFailsafe = 0x08;

using SbusFrame = std::array<std::uint8_t, kSbusFrameBytes>;

// Nearest SBUS count for a pulse width, clamped to the 11-bit range.
std::uint16_t sbus_counts_from_ns(std::int32_t width_ns) noexcept;
// Channels beyond frame.count are sent at 1500 µs (992).
void encode_sbus(const ChannelFrame& frame, std::uint8_t flags, SbusFrame& out) noexcept;

}  // namespace deckhand
