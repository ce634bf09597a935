#include "geometry/camera_model.h"

#include <cmath>

namespace deckhand {

CameraModel::CameraModel(std::string name, int width, int height, PixelFormat format, Intrinsics k,
                         Distortion d)
    : name_(std::move(name)), width_(width), height_(height), format_(format), k_(k), d_(d) {}

Vec2 CameraModel::distort_normalized(const Vec2& xn) const noexcept {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d_.k1 + r2 * (d_.k2 + r2 * d_.k3));
  const double xy2 = 2.0 * x * y;
  return {x * radial + d_.p1 * xy2 + d_.p2 * (r2 + 2.0 * x * x),
          y * radial + d_.p1 * (r2 + 2.0 * y * y) + d_.p2 * xy2};
}

std::optional<Vec2> CameraModel::undistort_normalized(const Vec2& xd) const noexcept {
  if (d_.is_zero()) {
    return xd;
  }
  Vec2 u = xd;
  for (int iter = 0; iter < 30; ++iter) {
    const double x = u.x(), y = u.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (d_.k1 + r2 * (d_.k2 + r2 * d_.k3));
    const double dradial = d_.k1 + r2 * (2.0 * d_.k2 + 3.0 * d_.k3 * r2);  // d radial / d r2
    const Vec2 f = distort_normalized(u) - xd;
    // Jacobian of the distortion map.
    const double j00 = radial + 2.0 * x * x * dradial + 2.0 * d_.p1 * y + 6.0 * d_.p2 * x;
    const double j01 = 2.0 * x * y * dradial + 2.0 * d_.p1 * x + 2.0 * d_.p2 * y;
    const double j10 = 2.0 * x * y * dradial + 2.0 * d_.p1 * x + 2.0 * d_.p2 * y;
    const double j11 = radial + 2.0 * y * y * dradial + 6.0 * d_.p1 * y + 2.0 * d_.p2 * x;
    const double det = j00 * j11 - j01 * j10;
    if (!(std::abs(det) > 1e-12)) {
      return std::nullopt;
    }
    const Vec2 step{(j11 * f.x() - j01 * f.y()) / det, (-j10 * f.x() + j00 * f.y()) / det};
    u -= step;
    if (step.squaredNorm() < 1e-30) {
      return u;
    }
  }
  const Vec2 residual = distort_normalized(u) - xd;
  if (residual.norm() < 1e-12) {
    return u;
  }
  return std::nullopt;
}

std::optional<Vec2> CameraModel::project(const Vec3& p_C) const noexcept {
  if (!(p_C.z() > 0.0)) {
    return std::nullopt;
  }
  const Vec2 xn{p_C.x() / p_C.z(), p_C.y() / p_C.z()};
  return normalized_to_pixel(distort_normalized(xn));
}

std::optional<Vec2> CameraModel::undistort_pixel(const Vec2& px) const noexcept {
  return undistort_normalized(pixel_to_normalized(px));
}

}  // namespace deckhand
