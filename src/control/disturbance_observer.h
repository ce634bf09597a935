#pragma once
// The horizontal force the air puts on the vehicle, from its own accelerometer (issue 20): a
// quadrotor's rotors push along its body z axis only, so the specific force's body x and y
// components (less the estimator's accelerometer bias) are drag — the mean wind's, the gusts',
// and the vehicle's own motion through the air. Low-passed and turned into the target's axes,
// the controller feeds its negative forward: a gust is answered when it pushes, not after it
// has moved the vehicle the few centimetres the position loop needs to see it, and the last
// metres flown on the estimate (out of the camera's view) are not blown off the target.
//
// Value type; thread-bound to the estimator+control thread; no allocation.
#include <cstdint>

#include "geometry/pose.h"

namespace deckhand::control {

class DisturbanceObserver {
 public:
  // `cutoff_hz`: the low-pass (rotor vibration and accelerometer noise out); `limit_m_s2`: the
  // estimate's magnitude is held below this (a knock or a touchdown is not a gust).
  DisturbanceObserver(double cutoff_hz, double limit_m_s2) noexcept;

  void reset() noexcept;
  // One IMU sample: specific force f_B [m/s², body], the estimator's accelerometer bias in body
  // axes, and its attitude R_TB.
  void add(std::int64_t t_ns, const Vec3& f_B, const Vec3& bias_B, const Mat3& R_TB) noexcept;
  // The air's horizontal acceleration of the vehicle [m/s²], target axes; zero before the first
  // sample.
  const Vec2& estimate_T() const noexcept { return d_T_; }

 private:
  double cutoff_hz_, limit_;
  std::int64_t last_t_ns_ = 0;
  bool primed_ = false;
  Vec2 d_T_ = Vec2::Zero();
};

}  // namespace deckhand::control
