#include "vision/moire/refraction.h"

#include "vision/moire/det_math.h"

namespace deckhand::moire {

Vec2 GratingOptics::offset(const Vec3& v) const noexcept {
  const Vec2 a{v.x() / v.z(), v.y() / v.z()};
  if (model == RefractionModel::kSmallAngle) {
    return a * (gap_m / index);
  }
  const double n2 = index * index;
  const double den = det_sqrt(n2 + (n2 - 1.0) * (a.x() * a.x() + a.y() * a.y()));
  return a * (gap_m / den);
}

Eigen::Matrix<double, 2, 3> GratingOptics::offset_jacobian(const Vec3& v) const noexcept {
  const double iz = 1.0 / v.z();
  const Vec2 a{v.x() * iz, v.y() * iz};
  // da/dv
  Eigen::Matrix<double, 2, 3> da;
  da << iz, 0, -a.x() * iz,  //
      0, iz, -a.y() * iz;
  Eigen::Matrix2d dd;  // dΔ/da
  if (model == RefractionModel::kSmallAngle) {
    dd = Eigen::Matrix2d::Identity() * (gap_m / index);
  } else {
    const double n2 = index * index;
    const double den = det_sqrt(n2 + (n2 - 1.0) * (a.x() * a.x() + a.y() * a.y()));
    const double k = gap_m / den;
    const double q = gap_m * (n2 - 1.0) / (den * den * den);
    dd << k - q * a.x() * a.x(), -q * a.x() * a.y(),  //
        -q * a.x() * a.y(), k - q * a.y() * a.y();
  }
  Eigen::Matrix<double, 2, 3> j;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 3; ++c) {
      j(r, c) = dd(r, 0) * da(0, c) + dd(r, 1) * da(1, c);
    }
  }
  return j;
}

bool GratingOptics::slope_from_offset(const Vec2& offset_m, Vec2* slope) const noexcept {
  if (model == RefractionModel::kSmallAngle) {
    *slope = offset_m * (index / gap_m);
    return true;
  }
  const double n2 = index * index;
  const double d2 = offset_m.x() * offset_m.x() + offset_m.y() * offset_m.y();
  const double room = gap_m * gap_m - d2 * (n2 - 1.0);
  if (!(room > 0)) {
    return false;
  }
  const double u2 = d2 * n2 / room;
  const double den = det_sqrt(n2 + (n2 - 1.0) * u2);
  *slope = offset_m * (den / gap_m);
  return true;
}

double WindowOptics::phase(const Vec3& v) const noexcept {
  const double delta = optics.offset(v)[axis_index()];
  return (2.0 * kDetPi / wavelength_m) * (delta - misalignment_m);
}

Eigen::Matrix<double, 1, 3> WindowOptics::phase_gradient(const Vec3& v) const noexcept {
  return optics.offset_jacobian(v).row(axis_index()) * (2.0 * kDetPi / wavelength_m);
}

double WindowOptics::offset_from_phase(double phase_rad) const noexcept {
  return phase_rad * wavelength_m / (2.0 * kDetPi) + misalignment_m;
}

WindowOptics window_optics(const MoireTarget& target, const MoireWindow& w, RefractionModel m) {
  WindowOptics o;
  o.optics.gap_m = target.gap_m;
  o.optics.index = target.refractive_index;
  o.optics.model = m;
  o.wavelength_m = w.wavelength_m;
  o.misalignment_m = w.misalignment_m;
  o.axis = w.axis;
  return o;
}

}  // namespace deckhand::moire
