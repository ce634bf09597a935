#include "imu/mip_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace deckhand::imu::mip {

Fletcher fletcher(std::span<const std::uint8_t> bytes) noexcept {
  Fletcher f;
  for (std::uint8_t c : bytes) {
    f.a = static_cast<std::uint8_t>(f.a + c);
    f.b = static_cast<std::uint8_t>(f.b + f.a);
  }
  return f;
}

bool fields_consistent(std::span<const std::uint8_t> payload) noexcept {
  std::size_t pos = 0;
  while (pos < payload.size()) {
    const std::size_t len = payload[pos];
    if (len < 2 || pos + len > payload.size()) {
      return false;
    }
    pos += len;
  }
  return true;
}

Parser::Parser() noexcept {
  sets_[kSetBase] = true;
  sets_[kSet3dm] = true;
  sets_[kSetImuData] = true;
}

void Parser::accept_sets(std::span<const std::uint8_t> sets) noexcept {
  sets_.fill(false);
  for (std::uint8_t s : sets) {
    sets_[s] = true;
  }
  len_ = 0;
}

void Parser::drop(std::size_t n) noexcept {
  std::memmove(buf_.data(), buf_.data() + n, len_ - n);
  len_ -= n;
}

void Parser::resync() noexcept {
  // Drop the false sync byte and everything up to the next candidate sync byte.
  std::size_t start = 1;
  while (start < len_ && buf_[start] != kSync1) {
    ++start;
  }
  stats_.skipped_bytes += start;
  drop(start);
}

Parser::Step Parser::step() noexcept {
  if (buf_[0] != kSync1) {  // what is left after a packet need not start a new one
    resync();
    return Step::kRejected;
  }
  if (len_ < 2) {
    return Step::kNeedMore;
  }
  if (buf_[1] != kSync2) {
    resync();
    return Step::kRejected;
  }
  if (len_ < 3) {
    return Step::kNeedMore;
  }
  if (!sets_[buf_[2]]) {
    resync();
    return Step::kRejected;
  }
  if (len_ < kHeaderBytes) {
    return Step::kNeedMore;
  }
  const std::size_t payload_len = buf_[3];
  const std::size_t n = kHeaderBytes + payload_len + 2;
  if (len_ < n) {
    return Step::kNeedMore;
  }
  const Fletcher f = fletcher(std::span(buf_.data(), n - 2));
  if (f.a != buf_[n - 2] || f.b != buf_[n - 1]) {
    ++stats_.bad_checksum;
    resync();
    return Step::kRejected;
  }
  const std::span<const std::uint8_t> payload(buf_.data() + kHeaderBytes, payload_len);
  if (!fields_consistent(payload)) {
    // A real packet (its checksum is good) with a layout we cannot trust: drop it whole.
    ++stats_.bad_field_layout;
    stats_.skipped_bytes += n;
    drop(n);
    return Step::kRejected;
  }
  packet_.descriptor_set = buf_[2];
  packet_.payload = payload;
  packet_.bytes = std::span<const std::uint8_t>(buf_.data(), n);
  return Step::kPacket;
}

namespace {

bool read_floats(const Field& f, std::size_t count, float* out, DecodeStats& stats) {
  if (f.data.size() != 4 * count) {
    ++stats.bad_field_length;
    return false;
  }
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = load_be_float(&f.data[4 * i]);
    if (!std::isfinite(out[i])) {
      ++stats.non_finite;
      return false;
    }
  }
  return true;
}

}  // namespace

bool decode_imu_data(const Packet& p, DecodedData& out, DecodeStats& stats) noexcept {
  if (p.descriptor_set != kSetImuData) {
    return false;
  }
  bool has_accel = false;
  bool has_gyro = false;
  bool has_euler = false;
  bool has_quat = false;
  bool bad = false;
  float accel[3];
  float gyro[3];
  float euler[3];
  float quat[4];
  out.has_ticks = false;
  p.for_each_field([&](const Field& f) {
    switch (f.descriptor) {
      case kFieldScaledAccel:
        has_accel = read_floats(f, 3, accel, stats);
        bad |= !has_accel;
        break;
      case kFieldScaledGyro:
        has_gyro = read_floats(f, 3, gyro, stats);
        bad |= !has_gyro;
        break;
      case kFieldEuler:
        has_euler = read_floats(f, 3, euler, stats);
        bad |= !has_euler;
        break;
      case kFieldQuaternion:
        has_quat = read_floats(f, 4, quat, stats);
        bad |= !has_quat;
        break;
      case kFieldInternalTimestamp:
        if (f.data.size() == 4) {
          out.ticks = load_be32(f.data.data());
          out.has_ticks = true;
        } else {
          ++stats.bad_field_length;
          bad = true;
        }
        break;
      default: ++stats.unknown_fields; break;
    }
  });
  if (bad) {
    return false;
  }
  if (!has_accel || !has_gyro) {
    ++stats.incomplete;
    return false;
  }
  ImuSample& s = out.sample;
  for (int k = 0; k < 3; ++k) {
    s.accel_B_m_s2[k] = static_cast<double>(accel[k]) * kStandardGravity_m_s2;
    s.gyro_B_rad_s[k] = static_cast<double>(gyro[k]);
  }
  s.has_attitude = false;
  if (has_euler) {
    s.has_attitude = true;
    s.attitude_NB = {static_cast<double>(euler[0]), static_cast<double>(euler[1]),
                     static_cast<double>(euler[2])};
  } else if (has_quat) {
    // (w, x, y, z) of R_NB — *check* the sense on hardware (some manuals describe the
    // NED-to-sensor rotation).
    Eigen::Quaterniond q(quat[0], quat[1], quat[2], quat[3]);
    if (q.norm() > 0.5) {
      q.normalize();
      s.has_attitude = true;
      s.attitude_NB = euler_from_rotation(q.toRotationMatrix());
    }
  }
  ++stats.samples;
  return true;
}

PacketBuilder::PacketBuilder(std::uint8_t descriptor_set) noexcept {
  buf_[0] = kSync1;
  buf_[1] = kSync2;
  buf_[2] = descriptor_set;
  buf_[3] = 0;
}

bool PacketBuilder::add_field(std::uint8_t descriptor,
                              std::span<const std::uint8_t> data) noexcept {
  const std::size_t field_len = data.size() + 2;
  if (field_len > 255 || buf_[3] + field_len > 255) {
    return false;
  }
  buf_[len_] = static_cast<std::uint8_t>(field_len);
  buf_[len_ + 1] = descriptor;
  std::copy(data.begin(), data.end(), buf_.begin() + static_cast<std::ptrdiff_t>(len_ + 2));
  len_ += field_len;
  buf_[3] = static_cast<std::uint8_t>(buf_[3] + field_len);
  return true;
}

bool PacketBuilder::add_floats(std::uint8_t descriptor, std::span<const float> values) noexcept {
  std::array<std::uint8_t, 252> tmp{};
  if (values.size() * 4 > tmp.size()) {
    return false;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    store_be_float(&tmp[4 * i], values[i]);
  }
  return add_field(descriptor, std::span(tmp.data(), values.size() * 4));
}

std::span<const std::uint8_t> PacketBuilder::finish() noexcept {
  const Fletcher f = fletcher(std::span(buf_.data(), len_));
  buf_[len_] = f.a;
  buf_[len_ + 1] = f.b;
  return std::span(buf_.data(), len_ + 2);
}

namespace {

std::size_t copy_out(std::span<const std::uint8_t> packet, std::span<std::uint8_t> out) {
  if (out.size() < packet.size()) {
    return 0;
  }
  std::copy(packet.begin(), packet.end(), out.begin());
  return packet.size();
}

}  // namespace

std::size_t encode_command(std::uint8_t set, std::uint8_t command,
                           std::span<const std::uint8_t> args,
                           std::span<std::uint8_t> out) noexcept {
  PacketBuilder b(set);
  if (!b.add_field(command, args)) {
    return 0;
  }
  return copy_out(b.finish(), out);
}

std::size_t encode_imu_message_format(std::span<const FormatEntry> entries,
                                      std::span<std::uint8_t> out) noexcept {
  std::array<std::uint8_t, 250> args{};
  if (2 + 3 * entries.size() > args.size()) {
    return 0;
  }
  args[0] = 1;  // function: use new settings
  args[1] = static_cast<std::uint8_t>(entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    args[2 + 3 * i] = entries[i].descriptor;
    store_be16(&args[3 + 3 * i], entries[i].decimation);
  }
  return encode_command(kSet3dm, kCmdImuMessageFormat,
                        std::span(args.data(), 2 + 3 * entries.size()), out);
}

int ack_code(const Packet& reply, std::uint8_t command) noexcept {
  int code = -1;
  reply.for_each_field([&](const Field& f) {
    if (f.descriptor == kFieldAckNack && f.data.size() == 2 && f.data[0] == command) {
      code = f.data[1];
    }
  });
  return code;
}

std::uint16_t imu_base_rate(const Packet& reply) noexcept {
  std::uint16_t rate = 0;
  reply.for_each_field([&](const Field& f) {
    if (f.descriptor == kFieldImuBaseRate && f.data.size() == 2) {
      rate = load_be16(f.data.data());
    }
  });
  return rate;
}

std::size_t encode_ack(std::uint8_t set, std::uint8_t command, std::uint8_t error,
                       std::span<std::uint8_t> out) noexcept {
  PacketBuilder b(set);
  const std::uint8_t data[] = {command, error};
  b.add_field(kFieldAckNack, data);
  return copy_out(b.finish(), out);
}

std::size_t encode_base_rate_reply(std::uint16_t rate_hz, std::span<std::uint8_t> out) noexcept {
  PacketBuilder b(kSet3dm);
  const std::uint8_t ack[] = {kCmdGetImuBaseRate, 0};
  b.add_field(kFieldAckNack, ack);
  std::uint8_t rate[2];
  store_be16(rate, rate_hz);
  b.add_field(kFieldImuBaseRate, rate);
  return copy_out(b.finish(), out);
}

std::size_t encode_imu_data(const DeviceData& d, std::span<const FormatEntry> format,
                            std::span<std::uint8_t> out) noexcept {
  PacketBuilder b(kSetImuData);
  for (const FormatEntry& e : format) {
    switch (e.descriptor) {
      case kFieldScaledAccel: {
        const float v[3] = {static_cast<float>(d.accel_B_m_s2.x() / kStandardGravity_m_s2),
                            static_cast<float>(d.accel_B_m_s2.y() / kStandardGravity_m_s2),
                            static_cast<float>(d.accel_B_m_s2.z() / kStandardGravity_m_s2)};
        b.add_floats(e.descriptor, v);
        break;
      }
      case kFieldScaledGyro: {
        const float v[3] = {static_cast<float>(d.gyro_B_rad_s.x()),
                            static_cast<float>(d.gyro_B_rad_s.y()),
                            static_cast<float>(d.gyro_B_rad_s.z())};
        b.add_floats(e.descriptor, v);
        break;
      }
      case kFieldEuler: {
        const float v[3] = {static_cast<float>(d.attitude_NB.roll_rad),
                            static_cast<float>(d.attitude_NB.pitch_rad),
                            static_cast<float>(d.attitude_NB.yaw_rad)};
        b.add_floats(e.descriptor, v);
        break;
      }
      case kFieldQuaternion: {
        Eigen::Quaterniond q(rotation_from_euler(d.attitude_NB));
        const float v[4] = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                            static_cast<float>(q.y()), static_cast<float>(q.z())};
        b.add_floats(e.descriptor, v);
        break;
      }
      case kFieldInternalTimestamp: {
        std::uint8_t t[4];
        store_be32(t, d.ticks);
        b.add_field(e.descriptor, t);
        break;
      }
      default: break;
    }
  }
  return copy_out(b.finish(), out);
}

}  // namespace deckhand::imu::mip
