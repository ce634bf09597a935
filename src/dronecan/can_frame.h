#pragma once
// A classic CAN frame, independent of SocketCAN's struct (src/ stays hardware-free; the driver
// converts). Value type; reentrant.
#include <array>
#include <cstdint>

namespace deckhand::dronecan {

struct CanFrame {
  std::uint32_t id = 0;  // 29-bit identifier (extended) or 11-bit (standard)
  bool extended = true;
  std::uint8_t len = 0;  // 0..8
  std::array<std::uint8_t, 8> data{};
  std::int64_t t_ns = 0;  // receive time (CLOCK_MONOTONIC), 0 when not known

  friend bool operator==(const CanFrame& a, const CanFrame& b) {
    return a.id == b.id && a.extended == b.extended && a.len == b.len && a.data == b.data;
  }
};

}  // namespace deckhand::dronecan
