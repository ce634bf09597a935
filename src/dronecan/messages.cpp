#include "dronecan/messages.h"

#include <algorithm>
#include <cmath>

#include "dronecan/dronecan.h"

namespace deckhand::dronecan {
namespace {

// MSB-first bit stream with libcanard's scalar convention.
class BitWriter {
 public:
  explicit BitWriter(std::span<std::uint8_t> out) : out_(out) {
    std::fill(out_.begin(), out_.end(), 0);
  }
  void put(std::uint64_t value, int bits) {
    std::uint8_t le[8];
    for (int i = 0; i < 8; ++i) {
      le[i] = static_cast<std::uint8_t>(value >> (8 * i));
    }
    if (bits % 8 != 0) {
      le[bits / 8] = static_cast<std::uint8_t>(le[bits / 8] << (8 - bits % 8));
    }
    for (int i = 0; i < bits; ++i) {
      const bool bit = ((le[i / 8] >> (7 - i % 8)) & 1) != 0;
      if (bit) {
        out_[pos_ / 8] = static_cast<std::uint8_t>(out_[pos_ / 8] | (0x80 >> (pos_ % 8)));
      }
      ++pos_;
    }
  }
  std::size_t bits() const { return pos_; }

 private:
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
};

class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint64_t get(int bits) {
    std::uint8_t le[8] = {};
    for (int i = 0; i < bits; ++i) {
      const bool bit = ((in_[pos_ / 8] >> (7 - pos_ % 8)) & 1) != 0;
      if (bit) {
        le[i / 8] = static_cast<std::uint8_t>(le[i / 8] | (0x80 >> (i % 8)));
      }
      ++pos_;
    }
    if (bits % 8 != 0) {
      le[bits / 8] = static_cast<std::uint8_t>(le[bits / 8] >> (8 - bits % 8));
    }
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) {
      v |= static_cast<std::uint64_t>(le[i]) << (8 * i);
    }
    return v;
  }
  std::int64_t get_signed(int bits) {
    const std::uint64_t v = get(bits);
    const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
    return static_cast<std::int64_t>((v ^ sign) - sign);
  }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
};

std::uint64_t coarse(double angle_rad) {
  const double c = std::clamp(std::nearbyint(angle_rad * kCoarseAngleMultiplier), -16.0, 15.0);
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(c)) & 0x1F;
}

}  // namespace

std::size_t encode_node_status(const NodeStatus& s, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kNodeStatusBytes) {
    return 0;
  }
  BitWriter w(out.first(kNodeStatusBytes));
  w.put(s.uptime_sec, 32);
  w.put(static_cast<std::uint64_t>(s.health), 2);
  w.put(static_cast<std::uint64_t>(s.mode), 3);
  w.put(s.sub_mode & 0x7u, 3);
  w.put(s.vendor_specific_status_code, 16);
  return kNodeStatusBytes;
}

bool decode_node_status(std::span<const std::uint8_t> in, NodeStatus& out) noexcept {
  if (in.size() < kNodeStatusBytes) {
    return false;
  }
  BitReader r(in);
  out.uptime_sec = static_cast<std::uint32_t>(r.get(32));
  out.health = static_cast<NodeHealth>(r.get(2));
  out.mode = static_cast<NodeMode>(r.get(3));
  out.sub_mode = static_cast<std::uint8_t>(r.get(3));
  out.vendor_specific_status_code = static_cast<std::uint16_t>(r.get(16));
  return true;
}

bool RangeMeasurement::valid_for_ekf() const noexcept {
  return reading == RangeReading::kValidRange && std::isfinite(range_m) && range_m > 0.0;
}

std::size_t encode_range_measurement(const RangeMeasurement& m,
                                     std::span<std::uint8_t> out) noexcept {
  if (out.size() < kRangeMeasurementBytes) {
    return 0;
  }
  BitWriter w(out.first(kRangeMeasurementBytes));
  w.put(m.timestamp_usec & ((std::uint64_t{1} << 56) - 1), 56);
  w.put(m.sensor_id, 8);
  w.put(coarse(m.beam_roll_rad), 5);
  w.put(coarse(m.beam_pitch_rad), 5);
  w.put(coarse(m.beam_yaw_rad), 5);
  w.put(m.orientation_defined ? 1 : 0, 1);
  w.put(float_to_half(static_cast<float>(m.field_of_view_rad)), 16);
  w.put(static_cast<std::uint64_t>(m.sensor_type) & 0x1F, 5);
  w.put(static_cast<std::uint64_t>(m.reading) & 0x7, 3);
  w.put(float_to_half(static_cast<float>(m.range_m)), 16);
  return kRangeMeasurementBytes;
}

bool decode_range_measurement(std::span<const std::uint8_t> in, RangeMeasurement& out) noexcept {
  if (in.size() < kRangeMeasurementBytes) {
    return false;
  }
  BitReader r(in);
  out.timestamp_usec = r.get(56);
  out.sensor_id = static_cast<std::uint8_t>(r.get(8));
  out.beam_roll_rad = static_cast<double>(r.get_signed(5)) / kCoarseAngleMultiplier;
  out.beam_pitch_rad = static_cast<double>(r.get_signed(5)) / kCoarseAngleMultiplier;
  out.beam_yaw_rad = static_cast<double>(r.get_signed(5)) / kCoarseAngleMultiplier;
  out.orientation_defined = r.get(1) != 0;
  out.field_of_view_rad = static_cast<double>(half_to_float(static_cast<std::uint16_t>(r.get(16))));
  out.sensor_type = static_cast<RangeSensorType>(r.get(5));
  out.reading = static_cast<RangeReading>(r.get(3));
  out.range_m = static_cast<double>(half_to_float(static_cast<std::uint16_t>(r.get(16))));
  return true;
}

}  // namespace deckhand::dronecan
