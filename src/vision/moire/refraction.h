#pragma once
// How a ray's direction becomes a moiré phase (SPEC §3; the paper's eqs. 3–9 and 11–15).
//
// A ray leaving the camera with direction v in T (v_z > 0: it travels down into the target)
// crosses the top ruling at z = 0 and, refracted by the acrylic (index n), the bottom ruling at
// z = d. The crossing points differ horizontally by
//     Δ = d · a / sqrt(n² + (n² - 1)|a|²),   a = (v_x, v_y) / v_z   (exact Snell)
//     Δ ≈ d · a / n                                              (small angle; the paper's k = n)
// Both rulings transmit where cos(2π(s - s0)/λ) >= 0 (bottom shifted by δ), so the light a pixel
// sees, averaged over the fine carrier, is a triangle wave of (Δ_s - δ) with period λ whose
// fundamental has phase
//     Φ = 2π (Δ_s - δ) / λ.
// Φ depends on the ray's direction only, not on where it meets the target: the fringes measure
// attitude, and position follows from where the lights say a ray lands (eq. 10).
//
// Value type; reentrant.
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::moire {

enum class RefractionModel : std::uint8_t { kExact, kSmallAngle };

struct GratingOptics {
  double gap_m = 0.012;
  double index = 1.49;
  RefractionModel model = RefractionModel::kExact;

  // Δ for a ray direction in T (any positive scale); gradient dΔ/dv when asked.
  Vec2 offset(const Vec3& v_T) const noexcept;
  Eigen::Matrix<double, 2, 3> offset_jacobian(const Vec3& v_T) const noexcept;
  // Inverse: the ray slope a = v_xy / v_z that produces offset Δ. False when |Δ| exceeds the
  // largest offset any ray can make (grazing incidence).
  bool slope_from_offset(const Vec2& offset_m, Vec2* slope) const noexcept;
};

// One window's fringe phase Φ for a ray, and the wavelength/misalignment it uses.
struct WindowOptics {
  GratingOptics optics;
  double wavelength_m = 0.001;
  double misalignment_m = 0.0;
  MoireAxis axis = MoireAxis::kX;

  int axis_index() const noexcept { return axis == MoireAxis::kX ? 0 : 1; }
  double phase(const Vec3& v_T) const noexcept;
  // dΦ/dv (row vector).
  Eigen::Matrix<double, 1, 3> phase_gradient(const Vec3& v_T) const noexcept;
  // The offset Δ_s this phase means (unwrapped phase in, metres out).
  double offset_from_phase(double phase_rad) const noexcept;
};

WindowOptics window_optics(const MoireTarget& target, const MoireWindow& w, RefractionModel m);

}  // namespace deckhand::moire
