#include "vision/moire/unwrap.h"

#include <cmath>
#include <limits>

#include "vision/moire/det_math.h"

namespace deckhand::moire {

int nearest_wrap(double predicted_rad, double measured_rad) noexcept {
  return static_cast<int>(std::floor((predicted_rad - measured_rad) / (2.0 * kDetPi) + 0.5));
}

namespace {

Vec3 slope_ray(const WindowOptics& o, double along, double across) {
  return o.axis == MoireAxis::kX ? Vec3(along, across, 1.0) : Vec3(across, along, 1.0);
}

}  // namespace

double eq10_position(const WindowOptics& optics, double start_m, double start_phase_rad,
                     double other_slope, double altitude_m) noexcept {
  const double delta = optics.offset_from_phase(start_phase_rad);
  const double n = optics.optics.index, d = optics.optics.gap_m;
  double slope;
  if (optics.optics.model == RefractionModel::kSmallAngle) {
    slope = delta * n / d;  // the paper's x = hkλ(φ + ψ)/(2πd) with k = n
  } else {
    const double n2 = n * n;
    const double room = d * d - delta * delta * (n2 - 1.0);
    if (!(room > 0)) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    slope = delta * det_sqrt((n2 + (n2 - 1.0) * other_slope * other_slope) / room);
  }
  // The start ray runs from the camera (z = -h) to (s0, ·, 0): slope = (s0 - c) / h.
  return start_m - altitude_m * slope;
}

double eq10_phase(const WindowOptics& optics, double start_m, double position_m, double other_slope,
                  double altitude_m) noexcept {
  const double slope = (start_m - position_m) / altitude_m;
  return optics.phase(slope_ray(optics, slope, other_slope));
}

PaperUnwrapper::PaperUnwrapper(const WindowOptics& fine, double fine_start_m,
                               const WindowOptics& coarse, double coarse_start_m)
    : fine_(fine), coarse_(coarse), fine_start_m_(fine_start_m), coarse_start_m_(coarse_start_m) {}

PaperAxisResult PaperUnwrapper::update(const PaperAxisInput& in) noexcept {
  PaperAxisResult r;
  if (!(in.altitude_m > 0) || (!in.fine_valid && !in.coarse_valid)) {
    return r;
  }
  double predicted = in.seed_position_m;
  if (have_history_) {
    const double dt = static_cast<double>(in.t_ns - last_t_ns_) * 1e-9;
    predicted = last_position_m_ + (dt > 0 && dt < 0.5 ? velocity_mps_ * dt : 0.0);
  }
  const double h = in.altitude_m;
  double coarse_x = std::numeric_limits<double>::quiet_NaN();
  if (in.coarse_valid) {
    r.coarse_wrap =
        nearest_wrap(eq10_phase(coarse_, coarse_start_m_, predicted, in.coarse_other_slope, h),
                     in.coarse_phase_rad);
    coarse_x =
        eq10_position(coarse_, coarse_start_m_, in.coarse_phase_rad + 2.0 * kDetPi * r.coarse_wrap,
                      in.coarse_other_slope, h);
  }
  if (in.fine_valid) {
    auto fine_at = [&](int wrap) {
      return eq10_position(fine_, fine_start_m_, in.fine_phase_rad + 2.0 * kDetPi * wrap,
                           in.fine_other_slope, h);
    };
    if (have_history_ || !in.coarse_valid) {
      r.fine_wrap = nearest_wrap(
          eq10_phase(fine_, fine_start_m_, predicted, in.fine_other_slope, h), in.fine_phase_rad);
    } else {
      r.fine_wrap = nearest_wrap(eq10_phase(fine_, fine_start_m_, coarse_x, in.fine_other_slope, h),
                                 in.fine_phase_rad);
    }
    double x = fine_at(r.fine_wrap);
    if (in.coarse_valid && std::isfinite(coarse_x)) {
      // π of fine phase, in metres, at this phase.
      const double half =
          std::abs(eq10_position(fine_, fine_start_m_,
                                 in.fine_phase_rad + 2.0 * kDetPi * r.fine_wrap + kDetPi,
                                 in.fine_other_slope, h) -
                   x);
      if (!(std::abs(x - coarse_x) < half)) {
        const int from_coarse = nearest_wrap(
            eq10_phase(fine_, fine_start_m_, coarse_x, in.fine_other_slope, h), in.fine_phase_rad);
        r.disagreement = from_coarse != r.fine_wrap;
        r.fine_wrap = from_coarse;
        x = fine_at(r.fine_wrap);
      }
    }
    r.position_m = x;
  } else {
    r.position_m = coarse_x;
    r.from_coarse = true;
  }
  r.valid = std::isfinite(r.position_m);
  if (r.valid) {
    if (have_history_) {
      const double dt = static_cast<double>(in.t_ns - last_t_ns_) * 1e-9;
      if (dt > 0 && dt < 0.5) {
        velocity_mps_ = 0.5 * velocity_mps_ + 0.5 * (r.position_m - last_position_m_) / dt;
      } else {
        velocity_mps_ = 0;
      }
    }
    have_history_ = true;
    last_position_m_ = r.position_m;
    last_t_ns_ = in.t_ns;
  }
  return r;
}

}  // namespace deckhand::moire
