#pragma once
// [imu] section of the daemon config. Header-only so deckhand_config can read it without
// linking the codecs (and without a library cycle). Value type; reentrant.
#include <cstdint>
#include <string>

#include "config/toml_reader.h"

namespace deckhand::imu {

// kMavlink: the autopilot's IMU and attitude over the [autopilot] link (companion mode).
enum class ImuProtocol : std::uint8_t { kNone, kGx1, kMip, kMavlink };

struct ImuConfig {
  ImuProtocol protocol = ImuProtocol::kNone;
  std::string device = "/dev/serial/by-id/usb-microstrain-imu";
  std::uint32_t baud = 38400;
  // GX1: the continuous-mode command, 0x31 (Euler + accel + rate) or 0x0C (quaternion +
  // vectors). MIP: the data rate asked for (decimation from the device's base rate).
  std::uint8_t gx1_command = 0x31;
  double rate_hz = 100.0;
  // Device timer period; 0 = the protocol's default (GX1 6.5536 ms, MIP 16 µs — *check*).
  double tick_period_us = 0.0;
  // Latency inside the device between sampling and the first byte on the wire.
  double device_latency_us = 0.0;
  double reply_timeout_ms = 200.0;  // start-up dialogue: per-reply timeout ...
  int retries = 3;                  // ... and attempts per command
  double reconnect_initial_ms = 100.0;
  double reconnect_max_ms = 5000.0;
  // No sample for this long (after streaming started) → drop the port and reconnect.
  double stall_timeout_ms = 500.0;
};

inline const char* to_string(ImuProtocol p) noexcept {
  switch (p) {
    case ImuProtocol::kNone: return "none";
    case ImuProtocol::kGx1: return "gx1";
    case ImuProtocol::kMip: return "mip";
    case ImuProtocol::kMavlink: return "mavlink";
  }
  return "?";
}

inline ImuConfig read_imu_config(TableReader& t) {
  ImuConfig c;
  const std::string p = t.choice_or("protocol", "none", {"none", "gx1", "mip", "mavlink"});
  c.protocol = p == "gx1"       ? ImuProtocol::kGx1
               : p == "mip"     ? ImuProtocol::kMip
               : p == "mavlink" ? ImuProtocol::kMavlink
                                : ImuProtocol::kNone;
  c.device = t.string_or("device", c.device);
  c.baud = static_cast<std::uint32_t>(
      t.integer_or("baud", c.protocol == ImuProtocol::kMip ? 115200 : 38400, 1200, 4000000));
  const std::string cmd = t.choice_or("gx1_command", "0x31", {"0x31", "0x0C"});
  c.gx1_command = cmd == "0x0C" ? 0x0C : 0x31;
  c.rate_hz = t.number_or("rate_hz", c.rate_hz, 1.0, 1000.0);
  c.tick_period_us = t.number_or("tick_period_us", c.tick_period_us, 0.0, 1e6);
  c.device_latency_us = t.number_or("device_latency_us", c.device_latency_us, 0.0, 1e5);
  c.reply_timeout_ms = t.number_or("reply_timeout_ms", c.reply_timeout_ms, 1.0, 10000.0);
  c.retries = static_cast<int>(t.integer_or("retries", c.retries, 1, 100));
  c.reconnect_initial_ms = t.number_or("reconnect_initial_ms", c.reconnect_initial_ms, 1.0, 6e4);
  c.reconnect_max_ms =
      t.number_or("reconnect_max_ms", c.reconnect_max_ms, c.reconnect_initial_ms, 6e5);
  c.stall_timeout_ms = t.number_or("stall_timeout_ms", c.stall_timeout_ms, 10.0, 6e4);
  t.finish();
  return c;
}

}  // namespace deckhand::imu
