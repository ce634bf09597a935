#include "control/disturbance_observer.h"

#include <cmath>

namespace deckhand::control {

DisturbanceObserver::DisturbanceObserver(double cutoff_hz, double limit_m_s2) noexcept
    : cutoff_hz_(cutoff_hz), limit_(limit_m_s2) {}

void DisturbanceObserver::reset() noexcept {
  primed_ = false;
  last_t_ns_ = 0;
  d_T_.setZero();
}

void DisturbanceObserver::add(std::int64_t t_ns, const Vec3& f_B, const Vec3& bias_B,
                              const Mat3& R_TB) noexcept {
  // Thrust is along −z_B: what remains in x_B, y_B is the air's (and the bias the estimator
  // has found); in T, its horizontal part.
  const Vec3 air_B(f_B.x() - bias_B.x(), f_B.y() - bias_B.y(), 0.0);
  const Vec3 air_T = R_TB * air_B;
  Vec2 d(air_T.x(), air_T.y());
  if (!std::isfinite(d.x()) || !std::isfinite(d.y())) {
    return;
  }
  const double n = d.norm();
  if (n > limit_) {
    d *= limit_ / n;
  }
  if (!primed_) {
    d_T_ = d;
    primed_ = true;
  } else {
    const double dt = static_cast<double>(t_ns - last_t_ns_) * 1e-9;
    if (dt > 0.0) {
      const double alpha = 1.0 - std::exp(-2.0 * 3.14159265358979323846 * cutoff_hz_ * dt);
      d_T_ += alpha * (d - d_T_);
    }
  }
  last_t_ns_ = t_ns;
}

}  // namespace deckhand::control
