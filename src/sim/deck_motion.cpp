#include "sim/deck_motion.h"

#include <algorithm>
#include <cmath>

namespace deckhand::sim {
namespace {

struct Value {
  double x = 0.0;
  double rate = 0.0;
};

Value sum(const std::array<Sinusoid, DeckMotionParams::kMaxComponents>& parts, double t) {
  Value v;
  for (const Sinusoid& s : parts) {
    const double w = 2.0 * kPi * s.frequency_hz;
    v.x += s.amplitude * std::sin(w * t + s.phase_rad);
    v.rate += s.amplitude * w * std::cos(w * t + s.phase_rad);
  }
  return v;
}

}  // namespace

Pose DeckState::world_from_deck() const {
  return {rotation_from_euler(attitude), Vec3(0.0, 0.0, heave_m)};
}

DeckState DeckMotion::at(double t_s) const noexcept {
  const Value h = sum(p_.heave, t_s);
  const Value r = sum(p_.roll, t_s);
  const Value q = sum(p_.pitch, t_s);
  DeckState d;
  d.heave_m = h.x;
  d.heave_rate_m_s = h.rate;
  d.attitude = {r.x, q.x, 0.0};
  d.attitude_rate_rad_s = Vec3(r.rate, q.rate, 0.0);
  return d;
}

double DeckMotion::surface_z(double t_s, double x_w, double y_w) const noexcept {
  // The plane through the deck centre with normal R·e_z: n·(p − c) = 0 solved for z.
  const DeckState d = at(t_s);
  const Vec3 n = rotation_from_euler(d.attitude).col(2);
  return d.heave_m - (n.x() * x_w + n.y() * y_w) / n.z();
}

double DeckMotion::surface_rate(double t_s, double x_w, double y_w) const noexcept {
  const double h = 1e-4;
  return (surface_z(t_s + h, x_w, y_w) - surface_z(t_s - h, x_w, y_w)) / (2.0 * h);
}

double DeckMotion::max_tilt(double t_s, double horizon_s, double step_s) const noexcept {
  double worst = 0.0;
  for (double t = t_s; t <= t_s + horizon_s + 1e-12; t += step_s) {
    const DeckState d = at(t);
    worst = std::max({worst, std::fabs(d.attitude.roll_rad), std::fabs(d.attitude.pitch_rad)});
  }
  return worst;
}

}  // namespace deckhand::sim
