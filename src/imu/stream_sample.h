#pragma once
// The host's side of a streaming IMU after the byte parser: the packet the daemon streams, the
// fixed delay its clock model assumes, and how a parsed packet becomes an ImuSample in SI units
// stamped on the host clock. The serial drivers (drivers/imu) and the simulator's in-process
// wire (sim/imu_wire.h) both call these, so what the simulator flies is what the vehicle flies.
// Reentrant; the DeviceClock passed in belongs to the caller's stream (thread-bound).
#include <array>
#include <cstddef>
#include <cstdint>

#include "imu/device_clock.h"
#include "imu/gx1_protocol.h"
#include "imu/imu_config.h"
#include "imu/imu_sample.h"
#include "imu/mip_protocol.h"

namespace deckhand::imu {

// The daemon opens IMU ports 8N1: ten bits per character.
constexpr std::int64_t char_time_8n1_ns(std::uint32_t baud) noexcept {
  return 10 * std::int64_t{1'000'000'000} / baud;
}

namespace gx1 {

// 16-bit timer; fixed delay = the streamed reply's wire time plus the device's latency.
DeviceClockConfig stream_clock(const ImuConfig& c) noexcept;

// A parsed reply → sample with its timer mapped through `clock`. `arrival_ns()` (the reply's
// last byte on the host clock) is asked for only once the reply converted, so a refused reply
// leaves the caller's arrival model untouched. False when the reply is not a sample.
template <typename ArrivalFn>
bool stream_sample(const Packet& p, const Gains& g, DeviceClock& clock, ArrivalFn&& arrival_ns,
                   ImuSample& out) noexcept {
  ImuSample s;
  if (!to_sample(p, g, s)) {
    return false;
  }
  s.t_arrival_ns = arrival_ns();
  const DeviceClock::Mapped m = clock.update(p.ticks(), s.t_arrival_ns);
  s.t_ns = m.t_ns;
  s.device_ticks = m.ticks;
  out = s;
  return true;
}

}  // namespace gx1

namespace mip {

// The IMU data fields the daemon asks for, in order.
inline constexpr std::array<std::uint8_t, 5> kStreamFields = {
    kFieldScaledAccel, kFieldScaledGyro, kFieldQuaternion, kFieldEuler, kFieldInternalTimestamp};
// 75 65 80 len + accel 14 + gyro 14 + quaternion 18 + Euler 14 + timestamp 6 + checksum 2.
inline constexpr std::size_t kStreamPacketBytes = 4 + 14 + 14 + 18 + 14 + 6 + 2;

// 32-bit internal timestamp; fixed delay = the data packet's wire time plus device latency.
DeviceClockConfig stream_clock(const ImuConfig& c) noexcept;

// An IMU data packet → sample: the internal timestamp mapped through `clock`, or, without one,
// the arrival minus the packet's wire time. `arrival_ns()` is asked for only once the packet
// decoded (as above). False (counted in `stats`) when the packet is not a sample.
template <typename ArrivalFn>
bool stream_sample(const Packet& p, DecodeStats& stats, DeviceClock& clock, std::int64_t char_ns,
                   ArrivalFn&& arrival_ns, ImuSample& out) noexcept {
  DecodedData d;
  if (!decode_imu_data(p, d, stats)) {
    return false;
  }
  ImuSample& s = d.sample;
  s.t_arrival_ns = arrival_ns();
  if (d.has_ticks) {
    const DeviceClock::Mapped m = clock.update(d.ticks, s.t_arrival_ns);
    s.t_ns = m.t_ns;
    s.device_ticks = m.ticks;
  } else {
    s.t_ns = s.t_arrival_ns - static_cast<std::int64_t>(p.bytes.size()) * char_ns;
  }
  out = s;
  return true;
}

}  // namespace mip

}  // namespace deckhand::imu
