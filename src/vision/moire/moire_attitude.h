#pragma once
// Pitch and roll from the fringe phase at the principal point (the paper's eqs. 11–16, with
// exact refraction; eqs. 12–15 are derived in docs/moire.md).
//
// A window's DFT gives ε, the measured phase minus the phase the planning pose predicted over
// the window's samples. For a candidate camera rotation R_TC the model predicts the window
// offset p(R) the same way, and the phase of the ray along the optical axis is Φ(R·ẑ); the
// measured phase there is therefore (eq. 16, with the model doing what ρ·x_g does in the paper)
//     φ_p = Φ(R·ẑ) + ε − p(R).
// φ_p fixes the optical axis' offset Δ between the rulings (eq. 15), hence its slope in T; the
// rotation is turned by the shortest arc onto that axis and the step repeated until p(R) = ε.
// Yaw (the rotation about the optical axis) is left to the lights.
//
// Value types and free functions; reentrant; no allocation.
#include <array>

#include "vision/moire/refraction.h"
#include "vision/moire/window_phase.h"
#include "vision/moire/window_sampler.h"

namespace deckhand::moire {

inline constexpr int kMaxModelPoints = 32;

// A decimated set of the window's kept sample positions, enough to predict p(R).
struct ModelPoints {
  std::array<Vec3, kMaxModelPoints> ray_C{};
  std::array<double, kMaxModelPoints> theta_rad{};
  int count = 0;
};
void select_model_points(const WindowPlan& plan, const WindowPhase& phase, ModelPoints* out);

// p(R): mean of Φ(R_TC·b) − θ over the model points.
double predicted_offset(const ModelPoints& pts, const WindowOptics& optics, const Mat3& R_TC);

struct AxisMeasurement {
  bool valid = false;
  const ModelPoints* points = nullptr;
  WindowOptics optics;
  double epsilon_rad = 0;  // unwrapped measured offset
};

// φ_p for one axis under R_TC.
double principal_point_phase(const AxisMeasurement& m, const Mat3& R_TC);

// The optical axis slope (v_x/v_z, v_y/v_z) that makes the ruling offsets equal `offset_m` on
// the axes marked in `have`; an axis not marked keeps `current`'s slope.
bool axis_slope_from_offsets(const GratingOptics& optics, const std::array<bool, 2>& have,
                             const Vec2& offset_m, const Vec2& current, Vec2* slope);

// Iterates the principal-point step; axes[0] measures x, axes[1] y. Returns the new R_TC and,
// per axis, the final φ_p (NaN for an axis without a measurement).
Mat3 solve_tilt(const std::array<AxisMeasurement, 2>& axes, const Mat3& R_TC_start,
                std::array<double, 2>* principal_phase, int max_iter = 8);

}  // namespace deckhand::moire
