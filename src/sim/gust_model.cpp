#include "sim/gust_model.h"

#include <algorithm>
#include <cmath>

namespace deckhand::sim {
namespace {

constexpr double kFtPerM = 1.0 / 0.3048;
constexpr double kMinHeightFt = 10.0;  // the low-altitude formulas' lower end
constexpr double kMinSpeedM_S = 0.5;   // below this the frozen field hardly moves: hold τ

}  // namespace

GustParams dryden_low_altitude(double height_m, double w20_m_s, double direction_rad,
                               double intensity_scale) noexcept {
  GustParams p;
  const double h_ft = std::max(height_m * kFtPerM, kMinHeightFt);
  const double k = 0.177 + 0.000823 * h_ft;
  const double sigma_w = 0.1 * std::max(w20_m_s, 0.0) * std::max(intensity_scale, 0.0);
  p.sigma_w_m_s = sigma_w;
  p.sigma_u_m_s = p.sigma_v_m_s = sigma_w / std::pow(k, 0.4);
  p.length_w_m = h_ft / kFtPerM;
  p.length_u_m = p.length_v_m = h_ft / std::pow(k, 1.2) / kFtPerM;
  p.speed_m_s = std::max(w20_m_s, kMinSpeedM_S);
  p.direction_rad = direction_rad;
  return p;
}

GustModel::GustModel(const GustParams& p, std::uint64_t seed) noexcept
    : p_(p),
      gauss_(render::mix64(seed ^ 0x67757374ULL)),
      cos_dir_(std::cos(p.direction_rad)),
      sin_dir_(std::sin(p.direction_rad)) {
  const double v = std::max(p.speed_m_s, kMinSpeedM_S);
  u_ = Channel{p.sigma_u_m_s, std::max(p.length_u_m, 1e-3) / v, false};
  v_ = Channel{p.sigma_v_m_s, std::max(p.length_v_m, 1e-3) / v, true};
  w_ = Channel{p.sigma_w_m_s, std::max(p.length_w_m, 1e-3) / v, true};
  // Start in the stationary distribution: gusts from the first step, not a ramp from calm.
  // First order: x ~ N(0, σ²). Second order (x1 the first lag, x2 the second, input intensity
  // σ²τ): Var x1 = σ²/2, Cov = Var x2 = σ²/4.
  u_.x1 = u_.sigma * gauss_.next();
  for (Channel* c : {&v_, &w_}) {
    c->x1 = c->sigma * std::sqrt(0.5) * gauss_.next();
    c->x2 = 0.5 * c->x1 + c->sigma / (2.0 * std::sqrt(2.0)) * gauss_.next();
  }
}

double GustModel::Channel::step(double step_s, double n) noexcept {
  if (step_s != dt) {
    dt = step_s;
    a = std::exp(-dt / tau);
    gain = sigma * std::sqrt((second_order ? 0.5 : 1.0) * (1.0 - a * a));
  }
  x1 = a * x1 + gain * n;  // exact AR(1) step of the first lag
  if (!second_order) {
    return x1;
  }
  // x1' = (−x1 + w)/τ, x2' = (x1 − x2)/τ (x1 held over the step), and y = (1 + √3 τ s) x2 =
  // x2 + √3 (x1 − x2): the stationary variance of y is σ².
  x2 = a * x2 + (1.0 - a) * x1;
  return x2 + std::sqrt(3.0) * (x1 - x2);
}

Vec3 GustModel::step(double dt) noexcept {
  if (!p_.enabled()) {
    return Vec3::Zero();
  }
  const double gu = u_.step(dt, gauss_.next());
  const double gv = v_.step(dt, gauss_.next());
  const double gw = w_.step(dt, gauss_.next());
  // u along the mean wind, v to its right (T is NED-like: z down), w vertical.
  return Vec3(cos_dir_ * gu - sin_dir_ * gv, sin_dir_ * gu + cos_dir_ * gv, gw);
}

}  // namespace deckhand::sim
