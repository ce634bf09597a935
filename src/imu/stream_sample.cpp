#include "imu/stream_sample.h"

namespace deckhand::imu {

DeviceClockConfig gx1::stream_clock(const ImuConfig& c) noexcept {
  DeviceClockConfig d;
  d.nominal_tick_s = c.tick_period_us > 0 ? c.tick_period_us * 1e-6 : kDefaultTickPeriod_s;
  d.tick_bits = 16;
  d.fixed_latency_ns =
      static_cast<std::int64_t>(reply_length(c.gx1_command)) * char_time_8n1_ns(c.baud) +
      static_cast<std::int64_t>(c.device_latency_us * 1e3);
  return d;
}

DeviceClockConfig mip::stream_clock(const ImuConfig& c) noexcept {
  DeviceClockConfig d;
  d.nominal_tick_s = c.tick_period_us > 0 ? c.tick_period_us * 1e-6 : kDefaultTickPeriod_s;
  d.tick_bits = 32;
  d.fixed_latency_ns = static_cast<std::int64_t>(kStreamPacketBytes) * char_time_8n1_ns(c.baud) +
                       static_cast<std::int64_t>(c.device_latency_us * 1e3);
  return d;
}

}  // namespace deckhand::imu
