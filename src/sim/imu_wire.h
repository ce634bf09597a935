#pragma once
// The simulated IMU's serial link, in process (issue 9): each ImuModel reading is encoded as the
// device would send it (GX1 0x31/0x0C words with the unit's gain scales and its 16-bit timer,
// or a MIP IMU data packet in the format the daemon's driver asks for with the 32-bit internal
// timestamp), fed through the real byte parser, converted by the real host-side code
// (imu/stream_sample.h, shared with drivers/imu) and stamped as the driver stamps it: the
// packet's last byte arrives `device_latency + bytes × character time` after the sample, and
// DeviceClock maps the device ticks back onto the host clock. So the flight core sees the
// device's quantisation, saturation and tick-resolution timestamps, not the model's doubles.
//
// The device timer runs from the host clock (no skew): ticks = ticks_at_zero + ⌊t / period⌋.
//
// Value type; no allocation after construction; thread-bound (one stream per instance).
#include <array>
#include <cstddef>
#include <cstdint>

#include "estimation/samples.h"
#include "imu/device_clock.h"
#include "imu/gx1_protocol.h"
#include "imu/imu_config.h"
#include "imu/imu_sample.h"
#include "imu/mip_protocol.h"
#include "imu/stream_sample.h"
#include "sim/imu_model.h"

namespace deckhand::sim {

struct ImuWireDevice {
  // protocol (kNone: the reading passes through untouched), baud, gx1_command (0x31 or 0x0C),
  // tick_period_us (0: the protocol's default), device_latency_us — as the daemon's [imu].
  imu::ImuConfig link;
  imu::gx1::Gains gx1_gains;  // the unit's EEPROM gain scales (the driver reads them at start)
  // A MIP sensor's full scale per axis (e.g. GX3-25: 5 g and 300 °/s); 0: unlimited. The GX1's
  // range is its 16-bit words' (gain scale / 1000 in g and rad/s), applied by its encoder.
  double mip_accel_range_m_s2 = 0.0;
  double mip_gyro_range_rad_s = 0.0;
  std::uint64_t ticks_at_zero = 0;  // device timer at host time 0 (it counts from power-up)
};

struct ImuWireStats {
  std::uint64_t bytes = 0;     // put on the wire (and fed to the parser)
  std::uint64_t packets = 0;   // framed by the parser
  std::uint64_t samples = 0;   // delivered
  std::uint64_t rejected = 0;  // parser rejections (bad checksum or layout, skipped bytes) and
                               // framed packets the converter refused
};

class ImuWire {
 public:
  // Throws std::invalid_argument for a rate <= 0, an unknown GX1 command, or a link too slow to
  // carry one packet per sample period (the device would fall ever further behind).
  ImuWire(const ImuWireDevice& device, double rate_hz);

  // One reading sampled at host time t_ns → `out` as the daemon's driver would produce it.
  // False when nothing came out of the parser and converter (counted in stats().rejected).
  bool deliver(const ImuReading& r, std::int64_t t_ns, est::ImuSample& out) noexcept;

  // The last delivered sample in full: arrival time, unwrapped ticks, the device's attitude.
  const imu::ImuSample& last() const noexcept { return last_; }
  ImuWireStats stats() const noexcept;
  imu::ImuProtocol protocol() const noexcept { return device_.link.protocol; }
  std::size_t packet_bytes() const noexcept { return packet_bytes_; }
  // From sampling to the packet's last byte at the host: device latency + wire time.
  std::int64_t delay_ns() const noexcept { return delay_ns_; }
  double tick_period_s() const noexcept { return tick_ns_ * 1e-9; }

 private:
  std::uint64_t device_ticks(std::int64_t t_ns) const noexcept;
  bool deliver_gx1(const ImuReading& r, std::int64_t t_ns) noexcept;
  bool deliver_mip(const ImuReading& r, std::int64_t t_ns) noexcept;

  ImuWireDevice device_;
  std::size_t packet_bytes_ = 0;
  std::int64_t char_ns_ = 0;
  std::int64_t delay_ns_ = 0;
  double tick_ns_ = 0.0;
  imu::gx1::Parser gx1_parser_;
  imu::mip::Parser mip_parser_;
  imu::mip::DecodeStats decode_stats_;
  std::array<imu::mip::FormatEntry, imu::mip::kStreamFields.size()> mip_format_{};
  imu::DeviceClock clock_;
  imu::ImuSample last_;
  std::uint64_t bytes_ = 0;
  std::uint64_t samples_ = 0;
  std::uint64_t refused_ = 0;  // framed but not converted, or the encoder wrote nothing
};

}  // namespace deckhand::sim
