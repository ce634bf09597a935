#pragma once
// One decoded IMU sample in SI units and the body frame (FRD, SPEC §1). Value type; reentrant.
#include <cstdint>

#include "geometry/pose.h"

namespace deckhand::imu {

inline constexpr double kStandardGravity_m_s2 = 9.80665;

struct ImuSample {
  std::int64_t t_ns = 0;          // sample time on CLOCK_MONOTONIC (device ticks mapped, see
                                  // DeviceClock), or arrival time when the device has no clock
  std::int64_t t_arrival_ns = 0;  // when its last byte was read
  std::int64_t device_ticks = 0;  // device timer, unwrapped
  Vec3 gyro_B_rad_s = Vec3::Zero();
  Vec3 accel_B_m_s2 = Vec3::Zero();  // specific force (≈ (0, 0, -g) level and at rest)
  bool has_attitude = false;
  EulerZyx attitude_NB;  // the device's own attitude estimate, body in its NED-like earth frame
};

}  // namespace deckhand::imu
