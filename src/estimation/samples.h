#pragma once
// Sensor samples the estimator consumes, in SI units and the frames of SPEC §1. Value types;
// reentrant.
#include <cstdint>

#include "geometry/pose.h"
#include "vision/pose_estimator.h"

namespace deckhand::est {

// One IMU sample: body FRD angular rate and specific force at its sample time.
struct ImuSample {
  std::int64_t t_ns = 0;  // sample time, CLOCK_MONOTONIC
  Vec3 gyro_rad_s = Vec3::Zero();
  Vec3 accel_m_s2 = Vec3::Zero();  // specific force: reads (0, 0, -g) level at rest
  // The device's own attitude solution when it has one (GX1 0x31, MIP Euler): roll and pitch
  // are gravity-referenced, which a moving deck's tilt is measured against (deck_observer.h).
  bool has_attitude = false;
  EulerZyx attitude;
};

// A rangefinder distance along the body z axis to the target plane (DroneCAN
// range_sensor.Measurement).
struct RangeSample {
  std::int64_t t_ns = 0;
  double distance_m = 0.0;
  double sigma_m = 0.0;  // 1σ; 0 → the configured default
};

// The deck plane from the range camera (vision/tof): the body's height above the deck and its roll
// and pitch relative to it (R_TB's ZYX angles; yaw is not observable from a plane).
struct DeckPlaneSample {
  std::int64_t t_ns = 0;  // capture time
  double height_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  Vec3 sigma = Vec3::Zero();  // 1σ of height [m], roll, pitch [rad]
};

// The part of a VisionMeasurement the filters use, stored compactly in the delayed-fusion
// buffer. Sigmas are 1σ, already floored and scaled by the configuration.
struct VisionSample {
  std::int64_t t_ns = 0;  // capture time
  std::uint32_t flags = 0;
  Vec3 p_TB = Vec3::Zero();
  Mat3 R_TB = Mat3::Identity();
  EulerZyx attitude;
  Vec3 sigma_p_m = Vec3::Zero();
  Vec3 sigma_att_rad = Vec3::Zero();  // roll, pitch, yaw
};

}  // namespace deckhand::est
