#pragma once
// The two DroneCAN messages deckhand uses, with DSDL bit layouts (sources in dronecan.h):
//   uavcan.protocol.NodeStatus (341), 56 bits:
//     uint32 uptime_sec | uint2 health | uint3 mode | uint3 sub_mode | uint16 vendor_specific
//   uavcan.equipment.range_sensor.Measurement (1050), 120 bits:
//     uavcan.Timestamp (truncated uint56 usec) | uint8 sensor_id |
//     uavcan.CoarseOrientation (int5[3] fixed_axis_roll_pitch_yaw, bool orientation_defined) |
//     float16 field_of_view [rad] | uint5 sensor_type | uint3 reading_type | float16 range [m]
// Fields are packed MSB-first; multi-byte scalars little-endian, a partial last byte in its top
// bits (libcanard's canardEncodeScalar convention). Value types and functions; reentrant.
#include <cstddef>
#include <cstdint>
#include <span>

namespace deckhand::dronecan {

enum class NodeHealth : std::uint8_t { kOk = 0, kWarning = 1, kError = 2, kCritical = 3 };
enum class NodeMode : std::uint8_t {
  kOperational = 0,
  kInitialization = 1,
  kMaintenance = 2,
  kSoftwareUpdate = 3,
  kOffline = 7
};

struct NodeStatus {
  std::uint32_t uptime_sec = 0;
  NodeHealth health = NodeHealth::kOk;
  NodeMode mode = NodeMode::kOperational;
  std::uint8_t sub_mode = 0;
  std::uint16_t vendor_specific_status_code = 0;
};
inline constexpr std::size_t kNodeStatusBytes = 7;
std::size_t encode_node_status(const NodeStatus& s, std::span<std::uint8_t> out) noexcept;
bool decode_node_status(std::span<const std::uint8_t> in, NodeStatus& out) noexcept;

enum class RangeSensorType : std::uint8_t { kUndefined = 0, kSonar = 1, kLidar = 2, kRadar = 3 };
enum class RangeReading : std::uint8_t {
  kUndefined = 0,
  kValidRange = 1,
  kTooClose = 2,
  kTooFar = 3
};

// A range reading in SI units, ready for the EKF when valid_for_ekf().
struct RangeMeasurement {
  std::int64_t t_ns = 0;             // receive time of the transfer's first frame
  std::uint64_t timestamp_usec = 0;  // the sensor's own (bus time base; 0 = unknown)
  std::uint8_t source_node_id = 0;
  std::uint8_t sensor_id = 0;
  bool orientation_defined = false;
  double beam_roll_rad = 0;  // fixed axes, body frame, 15° steps
  double beam_pitch_rad = 0;
  double beam_yaw_rad = 0;
  double field_of_view_rad = 0;
  RangeSensorType sensor_type = RangeSensorType::kUndefined;
  RangeReading reading = RangeReading::kUndefined;
  double range_m = 0;

  bool valid_for_ekf() const noexcept;
};
inline constexpr std::size_t kRangeMeasurementBytes = 15;
// CoarseOrientation: angle × 12/π, rounded, in int5.
inline constexpr double kCoarseAngleMultiplier = 4.7746482927568605;
std::size_t encode_range_measurement(const RangeMeasurement& m,
                                     std::span<std::uint8_t> out) noexcept;
// False when the payload is shorter than the DSDL layout (DroneCAN allows longer: ignored).
bool decode_range_measurement(std::span<const std::uint8_t> in, RangeMeasurement& out) noexcept;

}  // namespace deckhand::dronecan
