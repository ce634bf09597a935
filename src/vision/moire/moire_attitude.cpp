#include "vision/moire/moire_attitude.h"

#include <limits>

#include "vision/moire/det_linalg.h"

namespace deckhand::moire {

void select_model_points(const WindowPlan& plan, const WindowPhase& phase, ModelPoints* out) {
  out->count = 0;
  if (!plan.valid) {
    return;
  }
  const int spl = plan.segments_per_line();
  const int n = plan.segment_count();
  const int kept = phase.segments_kept;
  if (kept <= 0) {
    return;
  }
  // Evenly spread over the kept segments: the prediction averages the span the DFT did.
  const int take = kept < kMaxModelPoints ? kept : kMaxModelPoints;
  int ordinal = 0;
  for (int i = 0; i < n && out->count < take; ++i) {
    if (!phase.kept[static_cast<std::size_t>(i)]) {
      continue;
    }
    const int wanted = ((2 * out->count + 1) * kept) / (2 * take);
    if (ordinal++ != wanted) {
      continue;
    }
    const int line = i / spl, k = i % spl;
    const KnotGeometry& a = plan.geom_at(line, k);
    const KnotGeometry& b = plan.geom_at(line, k + 1);
    const auto c = static_cast<std::size_t>(out->count++);
    out->ray_C[c] = (a.ray_C + b.ray_C) * 0.5;
    out->theta_rad[c] = 0.5 * (a.theta_rad + b.theta_rad);
  }
}

double predicted_offset(const ModelPoints& pts, const WindowOptics& optics, const Mat3& R_TC) {
  if (pts.count == 0) {
    return 0;
  }
  double sum = 0;
  for (int i = 0; i < pts.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    sum += optics.phase(mulv(R_TC, pts.ray_C[k])) - pts.theta_rad[k];
  }
  return sum / pts.count;
}

double principal_point_phase(const AxisMeasurement& m, const Mat3& R_TC) {
  const Vec3 axis = R_TC.col(2);
  return m.optics.phase(axis) + m.epsilon_rad - predicted_offset(*m.points, m.optics, R_TC);
}

bool axis_slope_from_offsets(const GratingOptics& optics, const std::array<bool, 2>& have,
                             const Vec2& offset_m, const Vec2& current, Vec2* slope) {
  if (have[0] && have[1]) {
    return optics.slope_from_offset(offset_m, slope);
  }
  *slope = current;
  for (int i = 0; i < 2; ++i) {
    if (!have[static_cast<std::size_t>(i)]) {
      continue;
    }
    const double delta = offset_m[i], other = current[1 - i];
    const double n = optics.index, d = optics.gap_m;
    if (optics.model == RefractionModel::kSmallAngle) {
      (*slope)[i] = delta * n / d;
      continue;
    }
    // Δ = d·a / sqrt(n² + (n² − 1)(a² + b²)) solved for a with b fixed.
    const double n2 = n * n;
    const double room = d * d - delta * delta * (n2 - 1.0);
    if (!(room > 0)) {
      return false;
    }
    (*slope)[i] = delta * det_sqrt((n2 + (n2 - 1.0) * other * other) / room);
  }
  return true;
}

Mat3 solve_tilt(const std::array<AxisMeasurement, 2>& axes, const Mat3& R_TC_start,
                std::array<double, 2>* principal_phase, int max_iter) {
  Mat3 R = R_TC_start;
  const std::array<bool, 2> have{axes[0].valid, axes[1].valid};
  (*principal_phase)[0] = (*principal_phase)[1] = std::numeric_limits<double>::quiet_NaN();
  if (!have[0] && !have[1]) {
    return R;
  }
  const GratingOptics& optics = (have[0] ? axes[0] : axes[1]).optics.optics;
  for (int it = 0; it < max_iter; ++it) {
    Vec2 offset = Vec2::Zero();
    for (int a = 0; a < 2; ++a) {
      if (have[static_cast<std::size_t>(a)]) {
        const double phi = principal_point_phase(axes[static_cast<std::size_t>(a)], R);
        (*principal_phase)[static_cast<std::size_t>(a)] = phi;
        offset[a] = axes[static_cast<std::size_t>(a)].optics.offset_from_phase(phi);
      }
    }
    const Vec3 axis = R.col(2);
    const Vec2 current{axis.x() / axis.z(), axis.y() / axis.z()};
    Vec2 slope;
    if (!axis_slope_from_offsets(optics, have, offset, current, &slope)) {
      break;
    }
    const Vec3 target = normalized3(Vec3(slope.x(), slope.y(), 1.0));
    const Mat3 turn = rotation_between(normalized3(axis), target);
    R = orthonormalize(mul3(turn, R));
    const Vec2 d = slope - current;
    if (d.x() * d.x() + d.y() * d.y() < 1e-20) {  // 1e-10 of slope: far below any error
      break;
    }
  }
  return R;
}

}  // namespace deckhand::moire
