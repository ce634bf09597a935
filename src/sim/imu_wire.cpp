#include "sim/imu_wire.h"

#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

namespace deckhand::sim {
namespace {

using imu::ImuProtocol;

// The clock model the driver would run for this device. For kNone nothing uses it.
imu::DeviceClockConfig clock_for(const imu::ImuConfig& link) noexcept {
  switch (link.protocol) {
    case ImuProtocol::kGx1: return imu::gx1::stream_clock(link);
    case ImuProtocol::kMip: return imu::mip::stream_clock(link);
    case ImuProtocol::kNone:
    case ImuProtocol::kMavlink: break;
  }
  return {};
}

[[noreturn]] void refuse(const std::string& what) {
  throw std::invalid_argument("imu wire: " + what);
}

}  // namespace

ImuWire::ImuWire(const ImuWireDevice& device, double rate_hz)
    : device_(device), clock_(clock_for(device.link)) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    refuse("rate must be > 0");
  }
  const imu::ImuConfig& link = device_.link;
  if (link.protocol == ImuProtocol::kNone) {
    return;
  }
  if (link.baud == 0) {
    refuse("baud must be > 0");
  }
  if (link.protocol == ImuProtocol::kGx1) {
    if (link.gx1_command != imu::gx1::kCmdEulerAccelRate &&
        link.gx1_command != imu::gx1::kCmdQuaternionVectors) {
      refuse("GX1 streams 0x31 or 0x0C, not command " + std::to_string(link.gx1_command));
    }
    packet_bytes_ = imu::gx1::reply_length(link.gx1_command);
    // As the driver after start-up: only the streamed reply may start a candidate.
    const std::uint8_t only[] = {link.gx1_command};
    gx1_parser_.accept_only(only);
  } else {
    packet_bytes_ = imu::mip::kStreamPacketBytes;
    for (std::size_t i = 0; i < mip_format_.size(); ++i) {
      mip_format_[i] = {imu::mip::kStreamFields[i], 1};
    }
  }
  char_ns_ = imu::char_time_8n1_ns(link.baud);
  const imu::DeviceClockConfig c = clock_for(link);
  // The driver's fixed delay is the physical one here: the simulated device is exactly as
  // configured, so arrival − L is the sample time to the nanosecond.
  delay_ns_ = c.fixed_latency_ns;
  tick_ns_ = c.nominal_tick_s * 1e9;
  const double wire_s = static_cast<double>(packet_bytes_) * static_cast<double>(char_ns_) * 1e-9;
  if (wire_s * rate_hz > 1.0) {
    refuse(std::string(imu::to_string(link.protocol)) + " at " + std::to_string(link.baud) +
           " baud carries at most " + std::to_string(1.0 / wire_s) + " packets/s, not " +
           std::to_string(rate_hz));
  }
}

std::uint64_t ImuWire::device_ticks(std::int64_t t_ns) const noexcept {
  const auto k = static_cast<std::int64_t>(std::floor(static_cast<double>(t_ns) / tick_ns_));
  return device_.ticks_at_zero + static_cast<std::uint64_t>(k);
}

bool ImuWire::deliver(const ImuReading& r, std::int64_t t_ns, est::ImuSample& out) noexcept {
  bool ok = false;
  switch (device_.link.protocol) {
    case ImuProtocol::kNone:
    case ImuProtocol::kMavlink:  // the autopilot's IMU: no wire of ours to model
      last_ = imu::ImuSample{};
      last_.t_ns = t_ns;
      last_.t_arrival_ns = t_ns;
      last_.gyro_B_rad_s = r.gyro_B_rad_s;
      last_.accel_B_m_s2 = r.accel_B_m_s2;
      last_.has_attitude = true;
      last_.attitude_NB = r.attitude_NB;
      ok = true;
      break;
    case ImuProtocol::kGx1: ok = deliver_gx1(r, t_ns); break;
    case ImuProtocol::kMip: ok = deliver_mip(r, t_ns); break;
  }
  if (!ok) {
    return false;
  }
  out.t_ns = last_.t_ns;
  out.gyro_rad_s = last_.gyro_B_rad_s;
  out.accel_m_s2 = last_.accel_B_m_s2;
  out.has_attitude = last_.has_attitude;
  out.attitude = last_.attitude_NB;
  ++samples_;
  return true;
}

bool ImuWire::deliver_gx1(const ImuReading& r, std::int64_t t_ns) noexcept {
  imu::gx1::DeviceState st;
  st.attitude_NB = r.attitude_NB;
  st.accel_B_m_s2 = r.accel_B_m_s2;
  st.gyro_B_rad_s = r.gyro_B_rad_s;
  const auto ticks = static_cast<std::uint16_t>(device_ticks(t_ns));
  std::array<std::uint8_t, imu::gx1::kMaxReplyBytes> buf{};
  const std::size_t n =
      device_.link.gx1_command == imu::gx1::kCmdEulerAccelRate
          ? imu::gx1::encode_euler_accel_rate(st, device_.gx1_gains, ticks, buf)
          : imu::gx1::encode_quaternion_vectors(st, device_.gx1_gains, ticks, buf);
  if (n == 0) {
    ++refused_;
    return false;
  }
  bytes_ += n;
  const std::int64_t arrival = t_ns + delay_ns_;
  bool got = false;
  gx1_parser_.feed(std::span(buf.data(), n), [&](const imu::gx1::Packet& p, std::size_t) {
    if (imu::gx1::stream_sample(
            p, device_.gx1_gains, clock_, [&] { return arrival; }, last_)) {
      got = true;
    } else {
      ++refused_;
    }
  });
  return got;
}

bool ImuWire::deliver_mip(const ImuReading& r, std::int64_t t_ns) noexcept {
  imu::mip::DeviceData d;
  d.accel_B_m_s2 = r.accel_B_m_s2;
  d.gyro_B_rad_s = r.gyro_B_rad_s;
  // A MEMS axis saturates at its full scale; the float encoding itself has no limit.
  if (const double a = device_.mip_accel_range_m_s2; a > 0.0) {
    d.accel_B_m_s2 = d.accel_B_m_s2.cwiseMax(-a).cwiseMin(a);
  }
  if (const double g = device_.mip_gyro_range_rad_s; g > 0.0) {
    d.gyro_B_rad_s = d.gyro_B_rad_s.cwiseMax(-g).cwiseMin(g);
  }
  d.attitude_NB = r.attitude_NB;
  d.ticks = static_cast<std::uint32_t>(device_ticks(t_ns));
  imu::mip::Buffer buf{};
  const std::size_t n = imu::mip::encode_imu_data(d, mip_format_, buf);
  if (n == 0) {
    ++refused_;
    return false;
  }
  bytes_ += n;
  const std::int64_t arrival = t_ns + delay_ns_;
  bool got = false;
  mip_parser_.feed(std::span(buf.data(), n), [&](const imu::mip::Packet& p, std::size_t) {
    if (p.descriptor_set == imu::mip::kSetImuData &&
        imu::mip::stream_sample(
            p, decode_stats_, clock_, char_ns_, [&] { return arrival; }, last_)) {
      got = true;
    } else {
      ++refused_;
    }
  });
  return got;
}

ImuWireStats ImuWire::stats() const noexcept {
  const imu::gx1::ParserStats& g = gx1_parser_.stats();
  const imu::mip::ParserStats& m = mip_parser_.stats();
  ImuWireStats s;
  s.bytes = bytes_;
  s.packets = g.packets + m.packets;
  s.samples = samples_;
  s.rejected = refused_ + g.bad_checksum + g.skipped_bytes + m.bad_checksum + m.skipped_bytes +
               m.bad_field_layout;
  return s;
}

}  // namespace deckhand::sim
