#include "companion/truth_smoother.h"

#include <algorithm>

namespace deckhand::companion {

namespace {

// Where the truth lies relative to a truncated position, per axis [m]: (int32_t) of a negative
// value rounds it up (north of a southern latitude's truth, east of a western longitude's), of a
// positive one down.
void cell_of(const telemetry::SimState& s, const Vec2& quantum, Vec2& below, Vec2& above) {
  below(0) = s.lat_int < 0 ? -quantum(0) : 0.0;
  above(0) = s.lat_int < 0 ? 0.0 : quantum(0);
  below(1) = s.lon_int < 0 ? -quantum(1) : 0.0;
  above(1) = s.lon_int < 0 ? 0.0 : quantum(1);
}

}  // namespace

Vec2 TruthSmoother::add(const telemetry::SimState& s, std::int64_t t_remote_ns) noexcept {
  if (!have_) {
    origin_ = {s.lat_int, s.lon_int, 0.0};
  }
  const Vec2 q = ned_from_geodetic(origin_, s.lat_int, s.lon_int, 0.0).head<2>();
  const Vec2 quantum =
      ned_from_geodetic(origin_, origin_.lat_e7 + 1, origin_.lon_e7 + 1, 0.0).head<2>().cwiseAbs();
  Vec2 below, above;
  cell_of(s, quantum, below, above);
  const Vec2 centre = q + 0.5 * (below + above);
  const Vec2 v(s.vn, s.ve);
  const double dt = static_cast<double>(t_remote_ns - t_prev_ns_) * 1e-9;
  if (!have_ || t_remote_ns <= 0 || !(dt > 0.0) || dt > kMaxGapS || !v.allFinite()) {
    have_ = t_remote_ns > 0 && v.allFinite();
    integral_.setZero();
    offset_ = centre;
  } else {
    integral_ += 0.5 * (v_prev_ + v) * dt;
    offset_ += std::min(1.0, dt / kTauS) * (centre - integral_ - offset_);
  }
  Vec2 c = integral_ + offset_ - q;
  for (int i = 0; i < 2; ++i) {
    // The truth is in this cell; half a quantum of slack beyond it, so that an estimate a
    // little behind a crossing is not snapped to the cell's edge (a jump the vision would see).
    c(i) = std::clamp(c(i), below(i) - 0.5 * quantum(i), above(i) + 0.5 * quantum(i));
  }
  offset_ = q + c - integral_;  // what was clamped is not kept
  t_prev_ns_ = t_remote_ns;
  v_prev_ = v.allFinite() ? v : Vec2::Zero();
  correction_ = c;
  return correction_;
}

}  // namespace deckhand::companion
