#include "control/discrete.h"

namespace deckhand::control {

LeadCompensator::LeadCompensator(double gain, double zero_rad_s, double pole_rad_s, double rate_hz,
                                 double out_min, double out_max)
    : gain_(gain), out_min_(out_min), out_max_(out_max) {
  // K (p/z) (s + z)/(s + p) with s = c (1 − q⁻¹)/(1 + q⁻¹), c = 2/T.
  const double c = 2.0 * rate_hz;
  const double k = gain * pole_rad_s / zero_rad_s;
  b0_ = k * (c + zero_rad_s) / (c + pole_rad_s);
  b1_ = k * (zero_rad_s - c) / (c + pole_rad_s);
  a1_ = (pole_rad_s - c) / (c + pole_rad_s);
}

double LeadCompensator::step(double u) {
  // The stored output is the clamped one: the compensator has no integrator to wind up, and
  // this keeps its state consistent with what the plant received.
  const double y = std::clamp(b0_ * u + b1_ * u_ - a1_ * y_, out_min_, out_max_);
  u_ = u;
  y_ = y;
  return y;
}

void LeadCompensator::reset(double u) {
  u_ = u;
  y_ = std::clamp(gain_ * u, out_min_, out_max_);
}

double Pid::step(double error, double error_rate) {
  const double unsaturated_wo_i = g_.kp * error + g_.kd * error_rate;
  double candidate = integral_;
  if (g_.ki != 0.0) {
    const double e_prev = have_prev_ ? e_prev_ : error;
    candidate = std::clamp(integral_ + g_.ki * dt_ * 0.5 * (error + e_prev), -g_.integral_limit,
                           g_.integral_limit);
  }
  e_prev_ = error;
  have_prev_ = true;
  const double raw = unsaturated_wo_i + candidate;
  const bool high = raw > g_.out_max, low = raw < g_.out_min;
  // Integrate only when that does not push a saturated output further out.
  const bool winding = (high && candidate > integral_) || (low && candidate < integral_);
  if (!winding) {
    integral_ = candidate;
  }
  const double out = unsaturated_wo_i + integral_;
  saturated_ = out > g_.out_max || out < g_.out_min;
  return std::clamp(out, g_.out_min, g_.out_max);
}

}  // namespace deckhand::control
