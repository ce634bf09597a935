#include "imu/gx1_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace deckhand::imu::gx1 {
namespace {

constexpr std::uint8_t kKnown[] = {kCmdQuaternionVectors, kCmdEuler, kCmdContinuous, kCmdReadEeprom,
                                   kCmdEulerAccelRate};
constexpr double kEulerRadPerCount = 2.0 * kPi / 65536.0;  // 360/65536 degrees
constexpr double kQuaternionScale = 8192.0;
constexpr double kGainNumerator = 32768000.0;

// raw / (32768000 / gain) = raw * gain / 32768000.
double scaled(std::int16_t raw, double gain) {
  return static_cast<double>(raw) * gain / kGainNumerator;
}

std::uint16_t to_raw(double value, double counts_per_unit) {
  const double c = std::nearbyint(value * counts_per_unit);
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::clamp(c, -32768.0, 32767.0)));
}

}  // namespace

std::uint16_t checksum(std::span<const std::uint8_t> reply_head) noexcept {
  if (reply_head.empty()) {
    return 0;
  }
  std::uint32_t sum = reply_head[0];
  for (std::size_t i = 1; i + 2 <= reply_head.size(); i += 2) {
    sum += load_be16(&reply_head[i]);
  }
  return static_cast<std::uint16_t>(sum);
}

Parser::Parser() noexcept {
  for (std::uint8_t c : kKnown) {
    lengths_[c] = static_cast<std::uint8_t>(reply_length(c));
  }
}

void Parser::accept_only(std::span<const std::uint8_t> commands) noexcept {
  lengths_.fill(0);
  for (std::uint8_t c : commands) {
    lengths_[c] = static_cast<std::uint8_t>(reply_length(c));
  }
  len_ = 0;
}

bool Parser::check() noexcept {
  const std::size_t n = need_;
  const std::uint16_t sent = load_be16(&buf_[n - 2]);
  if (checksum(std::span(buf_.data(), n - 2)) != sent) {
    return false;
  }
  packet_.command = buf_[0];
  packet_.word_count = static_cast<std::uint8_t>((n - 3) / 2);
  for (std::size_t w = 0; w < packet_.word_count; ++w) {
    packet_.words[w] = load_be16(&buf_[1 + 2 * w]);
  }
  return true;
}

void Parser::consume(std::size_t n) noexcept {
  std::memmove(buf_.data(), buf_.data() + n, len_ - n);
  len_ -= n;
  need_ = len_ == 0 ? 0 : lengths_[buf_[0]];
  // A leftover that starts with a non-header byte is garbage too: rescan from the first header.
  if (len_ != 0 && need_ == 0) {
    resync();
  }
}

void Parser::resync() noexcept {
  // Drop the false header byte and look for the next plausible one among what was collected.
  std::size_t start = 1;
  while (start < len_ && lengths_[buf_[start]] == 0) {
    ++start;
  }
  stats_.skipped_bytes += start;
  std::memmove(buf_.data(), buf_.data() + start, len_ - start);
  len_ -= start;
  need_ = len_ == 0 ? 0 : lengths_[buf_[0]];
}

bool to_sample(const Packet& p, const Gains& g, ImuSample& out) noexcept {
  switch (p.command) {
    case kCmdEulerAccelRate:
      if (p.word_count != 10) {
        return false;
      }
      out.has_attitude = true;
      out.attitude_NB.roll_rad = p.signed_word(0) * kEulerRadPerCount;
      out.attitude_NB.pitch_rad = p.signed_word(1) * kEulerRadPerCount;
      out.attitude_NB.yaw_rad = p.signed_word(2) * kEulerRadPerCount;
      for (int k = 0; k < 3; ++k) {
        out.accel_B_m_s2[k] =
            scaled(p.signed_word(3 + k), g.accel_gain_scale) * kStandardGravity_m_s2;
        out.gyro_B_rad_s[k] = scaled(p.signed_word(6 + k), g.gyro_gain_scale);
      }
      return true;
    case kCmdQuaternionVectors: {
      if (p.word_count != 14) {
        return false;
      }
      // q = (w, x, y, z) of R_NB (*check* the sense on hardware: the manual's "orientation
      // matrix" is earth-to-body, M = R_NB^T).
      Eigen::Quaterniond q(p.signed_word(0) / kQuaternionScale, p.signed_word(1) / kQuaternionScale,
                           p.signed_word(2) / kQuaternionScale,
                           p.signed_word(3) / kQuaternionScale);
      if (q.norm() < 0.5) {
        return false;  // not a rotation: reject rather than normalise noise into an attitude
      }
      q.normalize();
      out.has_attitude = true;
      out.attitude_NB = euler_from_rotation(q.toRotationMatrix());
      for (int k = 0; k < 3; ++k) {
        out.accel_B_m_s2[k] =
            scaled(p.signed_word(7 + k), g.accel_gain_scale) * kStandardGravity_m_s2;
        out.gyro_B_rad_s[k] = scaled(p.signed_word(10 + k), g.gyro_gain_scale);
      }
      return true;
    }
    case kCmdEuler:
      if (p.word_count != 4) {
        return false;
      }
      out.has_attitude = true;
      out.attitude_NB.roll_rad = p.signed_word(0) * kEulerRadPerCount;
      out.attitude_NB.pitch_rad = p.signed_word(1) * kEulerRadPerCount;
      out.attitude_NB.yaw_rad = p.signed_word(2) * kEulerRadPerCount;
      return true;
    default: return false;
  }
}

std::size_t encode_reply(std::uint8_t command, std::span<const std::uint16_t> words,
                         std::span<std::uint8_t> out) noexcept {
  const std::size_t n = reply_length(command);
  if (n == 0 || out.size() < n || words.size() != (n - 3) / 2) {
    return 0;
  }
  out[0] = command;
  for (std::size_t w = 0; w < words.size(); ++w) {
    store_be16(&out[1 + 2 * w], words[w]);
  }
  store_be16(&out[n - 2], checksum(out.first(n - 2)));
  return n;
}

std::size_t encode_euler_accel_rate(const DeviceState& s, const Gains& g, std::uint16_t ticks,
                                    std::span<std::uint8_t> out) noexcept {
  const double per_rad = 1.0 / kEulerRadPerCount;
  const double accel_counts = kGainNumerator / g.accel_gain_scale / kStandardGravity_m_s2;
  const double gyro_counts = kGainNumerator / g.gyro_gain_scale;
  const std::uint16_t w[10] = {
      to_raw(s.attitude_NB.roll_rad, per_rad),  to_raw(s.attitude_NB.pitch_rad, per_rad),
      to_raw(s.attitude_NB.yaw_rad, per_rad),   to_raw(s.accel_B_m_s2.x(), accel_counts),
      to_raw(s.accel_B_m_s2.y(), accel_counts), to_raw(s.accel_B_m_s2.z(), accel_counts),
      to_raw(s.gyro_B_rad_s.x(), gyro_counts),  to_raw(s.gyro_B_rad_s.y(), gyro_counts),
      to_raw(s.gyro_B_rad_s.z(), gyro_counts),  ticks};
  return encode_reply(kCmdEulerAccelRate, w, out);
}

std::size_t encode_quaternion_vectors(const DeviceState& s, const Gains& g, std::uint16_t ticks,
                                      std::span<std::uint8_t> out) noexcept {
  Eigen::Quaterniond q(rotation_from_euler(s.attitude_NB));
  if (q.w() < 0) {
    q.coeffs() = -q.coeffs();
  }
  const double accel_counts = kGainNumerator / g.accel_gain_scale / kStandardGravity_m_s2;
  const double gyro_counts = kGainNumerator / g.gyro_gain_scale;
  const double mag_counts = kGainNumerator / g.mag_gain_scale;
  const std::uint16_t w[14] = {
      to_raw(q.w(), kQuaternionScale),          to_raw(q.x(), kQuaternionScale),
      to_raw(q.y(), kQuaternionScale),          to_raw(q.z(), kQuaternionScale),
      to_raw(s.mag_B_gauss.x(), mag_counts),    to_raw(s.mag_B_gauss.y(), mag_counts),
      to_raw(s.mag_B_gauss.z(), mag_counts),    to_raw(s.accel_B_m_s2.x(), accel_counts),
      to_raw(s.accel_B_m_s2.y(), accel_counts), to_raw(s.accel_B_m_s2.z(), accel_counts),
      to_raw(s.gyro_B_rad_s.x(), gyro_counts),  to_raw(s.gyro_B_rad_s.y(), gyro_counts),
      to_raw(s.gyro_B_rad_s.z(), gyro_counts),  ticks};
  return encode_reply(kCmdQuaternionVectors, w, out);
}

}  // namespace deckhand::imu::gx1
