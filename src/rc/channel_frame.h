#pragma once
// One frame of trainer-port channels and the PPM timing it is sent with. Widths are integer
// nanoseconds so every emitter (0.5 µs encoder ticks, SBUS counts, GPIO edges) rounds from the
// same exact value and output is identical on every architecture. Value types; reentrant.
#include <array>
#include <cstdint>

#include "config/ppm_config.h"

namespace deckhand {

struct ChannelFrame {
  static constexpr int kMaxChannels = kPpmMaxChannels;
  int count = 0;
  // Slot length of each channel: from its separator pulse's start to the next one's.
  std::array<std::int32_t, kMaxChannels> width_ns{};
};

struct PpmTiming {
  std::int64_t period_ns = 22'500'000;
  std::int32_t separator_ns = 300'000;
  bool idle_high = false;  // line idles high and pulses go low
};

PpmTiming ppm_timing(const PpmConfig& c) noexcept;
// Microseconds (config, command line) to the nanoseconds of ChannelFrame, rounded half away.
std::int32_t us_to_ns(double us) noexcept;

}  // namespace deckhand
