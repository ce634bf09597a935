#include "geometry/point_distortion.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace deckhand {

// ---- floating point ------------------------------------------------------------------------

template <typename T>
PointDistortion<T>::PointDistortion(const CameraModel& m) noexcept
    : fx_(static_cast<T>(m.intrinsics().fx)),
      fy_(static_cast<T>(m.intrinsics().fy)),
      cx_(static_cast<T>(m.intrinsics().cx)),
      cy_(static_cast<T>(m.intrinsics().cy)),
      k1_(static_cast<T>(m.distortion().k1)),
      k2_(static_cast<T>(m.distortion().k2)),
      p1_(static_cast<T>(m.distortion().p1)),
      p2_(static_cast<T>(m.distortion().p2)),
      k3_(static_cast<T>(m.distortion().k3)) {}

template <typename T>
Point2<T> PointDistortion<T>::distort_normalized(T x, T y) const noexcept {
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
  const T xy2 = T(2) * x * y;
  return {x * radial + p1_ * xy2 + p2_ * (r2 + T(2) * x * x),
          y * radial + p1_ * (r2 + T(2) * y * y) + p2_ * xy2};
}

template <typename T>
Point2<T> PointDistortion<T>::distort(Point2<T> xn) const noexcept {
  const Point2<T> d = distort_normalized(xn.x, xn.y);
  return {fx_ * d.x + cx_, fy_ * d.y + cy_};
}

template <typename T>
std::optional<Point2<T>> PointDistortion<T>::undistort(Point2<T> px) const noexcept {
  const T xd = (px.x - cx_) / fx_, yd = (px.y - cy_) / fy_;
  T x = xd, y = yd;
  // Converged when the step is below a few ulp of the coordinate.
  const T tol = std::numeric_limits<T>::epsilon() * T(4);
  for (int iter = 0; iter < 40; ++iter) {
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const T dradial = k1_ + r2 * (T(2) * k2_ + T(3) * k3_ * r2);
    const Point2<T> f = distort_normalized(x, y);
    const T fx = f.x - xd, fy = f.y - yd;
    const T j00 = radial + T(2) * x * x * dradial + T(2) * p1_ * y + T(6) * p2_ * x;
    const T j01 = T(2) * x * y * dradial + T(2) * p1_ * x + T(2) * p2_ * y;
    const T j11 = radial + T(2) * y * y * dradial + T(6) * p1_ * y + T(2) * p2_ * x;
    const T det = j00 * j11 - j01 * j01;
    if (!(std::abs(det) > T(1e-6))) {
      return std::nullopt;
    }
    const T sx = (j11 * fx - j01 * fy) / det, sy = (-j01 * fx + j00 * fy) / det;
    x -= sx;
    y -= sy;
    if (std::abs(sx) <= tol * (T(1) + std::abs(x)) && std::abs(sy) <= tol * (T(1) + std::abs(y))) {
      break;
    }
  }
  const Point2<T> f = distort_normalized(x, y);
  const T residual = std::abs(f.x - xd) + std::abs(f.y - yd);
  if (!(residual <=
        T(64) * std::numeric_limits<T>::epsilon() * (T(1) + std::abs(xd) + std::abs(yd)))) {
    return std::nullopt;
  }
  return Point2<T>{x, y};
}

template <typename T>
std::optional<Point2<T>> PointDistortion<T>::undistort_to_pixel(Point2<T> px) const noexcept {
  const auto xn = undistort(px);
  if (!xn) {
    return std::nullopt;
  }
  return Point2<T>{fx_ * xn->x + cx_, fy_ * xn->y + cy_};
}

template class PointDistortion<float>;
template class PointDistortion<double>;

// ---- fixed point ---------------------------------------------------------------------------

namespace {

using i64 = std::int64_t;
using i32 = std::int32_t;

// (a·b) >> shift, rounded to nearest; a, b in int32 range so the product fits int64.
constexpr i64 mulq(i64 a, i64 b, int shift) noexcept {
  return (a * b + (i64{1} << (shift - 1))) >> shift;
}

constexpr bool fits32(i64 v) noexcept {
  return v >= std::numeric_limits<i32>::min() && v <= std::numeric_limits<i32>::max();
}

// Rounded division of an int64 by a positive int64.
constexpr i64 div_round(i64 num, i64 den) noexcept {
  return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

std::optional<i32> to_q(double v, int bits) noexcept {
  const double s = std::ldexp(v, bits);
  if (!(std::fabs(s) < 2147483647.0)) {
    return std::nullopt;
  }
  return static_cast<i32>(std::llround(s));
}

// Normalised inputs beyond √2 per axis would overflow r² in Q2.29.
constexpr i64 kNormLimit = static_cast<i64>(1.4142 * (1 << 29));

}  // namespace

std::optional<FixedPointDistortion> FixedPointDistortion::create(const CameraModel& m) noexcept {
  FixedPointDistortion f;
  const auto& k = m.intrinsics();
  const auto& d = m.distortion();
  const auto fx = to_q(k.fx, kPixelBits), fy = to_q(k.fy, kPixelBits);
  const auto cx = to_q(k.cx, kPixelBits), cy = to_q(k.cy, kPixelBits);
  const auto k1 = to_q(d.k1, kCoeffBits), k2 = to_q(d.k2, kCoeffBits), k3 = to_q(d.k3, kCoeffBits);
  const auto p1 = to_q(d.p1, kCoeffBits), p2 = to_q(d.p2, kCoeffBits);
  if (!fx || !fy || !cx || !cy || !k1 || !k2 || !k3 || !p1 || !p2 || *fx <= 0 || *fy <= 0) {
    return std::nullopt;
  }
  f.fx_ = *fx;
  f.fy_ = *fy;
  f.cx_ = *cx;
  f.cy_ = *cy;
  f.k1_ = *k1;
  f.k2_ = *k2;
  f.k3_ = *k3;
  f.p1_ = *p1;
  f.p2_ = *p2;
  return f;
}

bool FixedPointDistortion::distort_normalized(i32 x, i32 y, i32& xd, i32& yd) const noexcept {
  if (std::abs(i64{x}) > kNormLimit || std::abs(i64{y}) > kNormLimit) {
    return false;
  }
  const i64 x2 = mulq(x, x, kNormBits), y2 = mulq(y, y, kNormBits), xy = mulq(x, y, kNormBits);
  const i64 r2 = x2 + y2;  // Q2.29, < 4
  // Horner in Q8.23: a = k1 + r2·(k2 + r2·k3); radial = 1 + r2·a.
  i64 a = k3_;
  a = k2_ + mulq(a, r2, kNormBits);
  if (!fits32(a)) {
    return false;
  }
  a = k1_ + mulq(a, r2, kNormBits);
  if (!fits32(a)) {
    return false;
  }
  const i64 radial = (i64{1} << kCoeffBits) + mulq(a, r2, kNormBits);
  if (!fits32(radial)) {
    return false;
  }
  const i64 ox = mulq(x, radial, kCoeffBits) + 2 * mulq(p1_, xy, kCoeffBits) +
                 mulq(p2_, r2, kCoeffBits) + 2 * mulq(p2_, x2, kCoeffBits);
  const i64 oy = mulq(y, radial, kCoeffBits) + mulq(p1_, r2, kCoeffBits) +
                 2 * mulq(p1_, y2, kCoeffBits) + 2 * mulq(p2_, xy, kCoeffBits);
  if (!fits32(ox) || !fits32(oy)) {
    return false;
  }
  xd = static_cast<i32>(ox);
  yd = static_cast<i32>(oy);
  return true;
}

bool FixedPointDistortion::distort(Point2<i32> xn, Point2<i32>& px) const noexcept {
  i32 xd = 0, yd = 0;
  if (!distort_normalized(xn.x, xn.y, xd, yd)) {
    return false;
  }
  const i64 u = i64{cx_} + mulq(fx_, xd, kNormBits);
  const i64 v = i64{cy_} + mulq(fy_, yd, kNormBits);
  if (!fits32(u) || !fits32(v)) {
    return false;
  }
  px = {static_cast<i32>(u), static_cast<i32>(v)};
  return true;
}

bool FixedPointDistortion::undistort(Point2<i32> px, Point2<i32>& xn) const noexcept {
  // Distorted normalised coordinates: (px − c)/f in Q2.29.
  const i64 xd64 = div_round((i64{px.x} - cx_) * (i64{1} << kNormBits), fx_);
  const i64 yd64 = div_round((i64{px.y} - cy_) * (i64{1} << kNormBits), fy_);
  if (std::abs(xd64) > kNormLimit || std::abs(yd64) > kNormLimit) {
    return false;
  }
  const i32 xd = static_cast<i32>(xd64), yd = static_cast<i32>(yd64);
  i64 x = xd, y = yd;
  // The Jacobian only steers Newton; Q16 is plenty for it and keeps every product in 64 bits.
  constexpr int kJ = 16;
  constexpr int kDown = kNormBits - kJ, kCoeffDown = kCoeffBits - kJ;
  const i64 k1 = k1_ >> kCoeffDown, k2 = k2_ >> kCoeffDown, k3 = k3_ >> kCoeffDown;
  const i64 p1 = p1_ >> kCoeffDown, p2 = p2_ >> kCoeffDown;
  // The forward map is itself quantised (radial in Q8.23 times x: steps of ~30 LSB of Q2.29,
  // 6e-8 in normalised units), so Newton ends in a small limit cycle rather than at zero: keep
  // the iterate with the smallest residual and accept it within kAccept.
  constexpr i64 kAccept = 128;  // 2.4e-7 normalised: 2.4e-4 px at f = 1000 px
  i64 best = std::numeric_limits<i64>::max();
  i64 best_x = 0, best_y = 0;
  for (int iter = 0; iter < 30; ++iter) {
    i32 fx = 0, fy = 0;
    if (!distort_normalized(static_cast<i32>(x), static_cast<i32>(y), fx, fy)) {
      return false;
    }
    const i64 ex = i64{fx} - xd, ey = i64{fy} - yd;
    const i64 err = std::max(std::abs(ex), std::abs(ey));
    if (err < best) {
      best = err;
      best_x = x;
      best_y = y;
    }
    if (err <= 2 || (iter >= 6 && best <= kAccept)) {
      break;
    }
    const i64 xj = x >> kDown, yj = y >> kDown;
    const i64 r2 = mulq(xj, xj, kJ) + mulq(yj, yj, kJ);
    const i64 radial = (i64{1} << kJ) + mulq(r2, k1 + mulq(r2, k2 + mulq(r2, k3, kJ), kJ), kJ);
    const i64 dradial = k1 + mulq(r2, 2 * k2 + 3 * mulq(k3, r2, kJ), kJ);
    const i64 j00 = radial + 2 * mulq(mulq(xj, xj, kJ), dradial, kJ) + 2 * mulq(p1, yj, kJ) +
                    6 * mulq(p2, xj, kJ);
    const i64 j01 =
        2 * mulq(mulq(xj, yj, kJ), dradial, kJ) + 2 * mulq(p1, xj, kJ) + 2 * mulq(p2, yj, kJ);
    const i64 j11 = radial + 2 * mulq(mulq(yj, yj, kJ), dradial, kJ) + 6 * mulq(p1, yj, kJ) +
                    2 * mulq(p2, xj, kJ);
    const i64 det = mulq(j00, j11, kJ) - mulq(j01, j01, kJ);
    if (det < (i64{1} << (kJ - 10))) {
      return false;  // the map folds over here: no unique inverse
    }
    const i64 sx = div_round(j11 * ex - j01 * ey, det);
    const i64 sy = div_round(-j01 * ex + j00 * ey, det);
    x -= sx;
    y -= sy;
    if (std::abs(x) > kNormLimit || std::abs(y) > kNormLimit) {
      return false;
    }
  }
  if (best > kAccept) {
    return false;
  }
  xn = {static_cast<i32>(best_x), static_cast<i32>(best_y)};
  return true;
}

std::int32_t FixedPointDistortion::pixel_q(double px) noexcept {
  return static_cast<std::int32_t>(std::llround(std::ldexp(px, kPixelBits)));
}
double FixedPointDistortion::pixel_from_q(std::int32_t q) noexcept {
  return std::ldexp(static_cast<double>(q), -kPixelBits);
}
std::int32_t FixedPointDistortion::norm_q(double xn) noexcept {
  return static_cast<std::int32_t>(std::llround(std::ldexp(xn, kNormBits)));
}
double FixedPointDistortion::norm_from_q(std::int32_t q) noexcept {
  return std::ldexp(static_cast<double>(q), -kNormBits);
}

}  // namespace deckhand
