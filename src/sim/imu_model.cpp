#include "sim/imu_model.h"

#include <algorithm>
#include <cmath>

#include "render/det_math.h"

namespace deckhand::sim {

ImuModel::ImuModel(const ImuErrors& e, double rate_hz, std::uint64_t seed) noexcept
    : e_(e),
      rate_hz_(rate_hz),
      gauss_(seed),
      gyro_bias_(e.gyro_bias_rad_s),
      accel_bias_(e.accel_bias_m_s2) {}

Vec3 ImuModel::gaussian3() noexcept {
  const double x = gauss_.next();
  const double y = gauss_.next();
  const double z = gauss_.next();
  return {x, y, z};
}

ImuReading ImuModel::sample(const Vehicle& v, double t_s) noexcept {
  (void)t_s;
  const double dt = 1.0 / rate_hz_;
  const double sqrt_rate = std::sqrt(rate_hz_);
  // Random walks first (the bias of this sample), then white noise of the sample period: a
  // density n [unit/√Hz] sampled at f gives σ = n·√f.
  gyro_bias_ += e_.gyro_bias_walk_rad_s2_rthz * std::sqrt(dt) * gaussian3();
  accel_bias_ += e_.accel_bias_walk_m_s3_rthz * std::sqrt(dt) * gaussian3();
  ImuReading r;
  r.gyro_B_rad_s =
      v.state().omega_B + gyro_bias_ + e_.gyro_noise_rad_s_rthz * sqrt_rate * gaussian3();
  r.accel_B_m_s2 = v.specific_force_B() + v.impact_dv_B() * rate_hz_ + accel_bias_ +
                   e_.accel_noise_m_s2_rthz * sqrt_rate * gaussian3();
  if (e_.vibration_m_s2 > 0.0) {
    // Two-blade rotors: the fundamental at twice the mean rotor speed; amplitude ∝ speed².
    const VehicleParams& p = v.params();
    const double max_each = 0.25 * p.max_thrust_n;
    double mean_speed = 0.0;
    for (double t : v.state().rotor_n) {
      mean_speed += 0.25 * p.max_rotor_speed_rad_s * std::sqrt(std::max(t, 0.0) / max_each);
    }
    const double hover_speed = p.max_rotor_speed_rad_s * std::sqrt(p.hover_collective());
    const double k = mean_speed / hover_speed;
    vibration_phase_ = std::fmod(vibration_phase_ + 2.0 * mean_speed * dt, 2.0 * kPi);
    const double a = e_.vibration_m_s2 * k * k;
    r.accel_B_m_s2 +=
        a * Vec3(0.3 * render::det::sin(vibration_phase_), 0.3 * render::det::cos(vibration_phase_),
                 render::det::sin(vibration_phase_));
  }
  r.attitude_NB = euler_from_rotation(v.state().q_TB.toRotationMatrix());
  r.attitude_NB.roll_rad += e_.ahrs_tilt_bias_rad.x();
  r.attitude_NB.pitch_rad += e_.ahrs_tilt_bias_rad.y();
  if (e_.ahrs_tilt_noise_rad > 0.0) {  // drawn only when asked: the other streams stay as they were
    r.attitude_NB.roll_rad += e_.ahrs_tilt_noise_rad * gauss_.next();
    r.attitude_NB.pitch_rad += e_.ahrs_tilt_noise_rad * gauss_.next();
  }
  return r;
}

}  // namespace deckhand::sim
