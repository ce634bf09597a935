#pragma once
// The simulated IMU (issue 9): what a strapdown IMU at the CG reads from the simulated vehicle —
// body rates and specific force with white noise, random-walk biases and rotor vibration —
// sampled at its own rate. The simulator feeds these through the real device encoders (GX1 or
// MIP) and parsers, so this is only the physics and the sensor errors. Noise figures as in [ekf]:
// densities per √Hz, walks per √s.
//
// Value type; deterministic for a seed on every architecture; no allocation per sample.
#include <cstdint>

#include "geometry/pose.h"
#include "render/random.h"
#include "sim/vehicle.h"

namespace deckhand::sim {

struct ImuErrors {
  double gyro_noise_rad_s_rthz = 0.003;
  double accel_noise_m_s2_rthz = 0.03;
  double gyro_bias_walk_rad_s2_rthz = 5e-5;
  double accel_bias_walk_m_s3_rthz = 5e-4;
  Vec3 gyro_bias_rad_s = Vec3::Zero();  // at start
  Vec3 accel_bias_m_s2 = Vec3::Zero();
  // Rotor vibration on the accelerometer: amplitude [m/s²] at the rotors' mean speed (the
  // frequency follows the rotor speed, the amplitude its square).
  double vibration_m_s2 = 0.0;
  // The device's own attitude solution (what a moving deck's tilt is measured against): a
  // roll/pitch offset (mounting, the filter's own bias) and white noise per sample.
  Vec2 ahrs_tilt_bias_rad = Vec2::Zero();
  double ahrs_tilt_noise_rad = 0.0;
};

struct ImuReading {
  Vec3 gyro_B_rad_s = Vec3::Zero();
  Vec3 accel_B_m_s2 = Vec3::Zero();
  EulerZyx attitude_NB;  // the device's own attitude estimate (GX1 0x31, MIP Euler)
};

class ImuModel {
 public:
  ImuModel(const ImuErrors& e, double rate_hz, std::uint64_t seed) noexcept;
  // One sample of the vehicle's present state, `t_s` its time (for the vibration phase). Call
  // once per 1/rate_hz.
  ImuReading sample(const Vehicle& v, double t_s) noexcept;
  const Vec3& gyro_bias() const noexcept { return gyro_bias_; }
  const Vec3& accel_bias() const noexcept { return accel_bias_; }
  double rate_hz() const noexcept { return rate_hz_; }

 private:
  Vec3 gaussian3() noexcept;

  ImuErrors e_;
  double rate_hz_;
  render::GaussianSampler gauss_;
  Vec3 gyro_bias_;
  Vec3 accel_bias_;
  double vibration_phase_ = 0.0;
};

}  // namespace deckhand::sim
