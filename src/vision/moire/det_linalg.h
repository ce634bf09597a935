#pragma once
// 3-vector and 3×3 helpers with a fixed summation order. Eigen may vectorise a product on one
// target and not on another (armhf has no double NEON), which changes the rounding; these keep
// every build's bits identical (see det_math.h for why that matters). Reentrant.
#include "geometry/pose.h"
#include "vision/moire/det_math.h"

namespace deckhand::moire {

inline double dot3(const Vec3& a, const Vec3& b) {
  return (a.x() * b.x() + a.y() * b.y()) + a.z() * b.z();
}
inline Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(),
          a.x() * b.y() - a.y() * b.x()};
}
inline double norm3(const Vec3& a) {
  return det_sqrt(dot3(a, a));
}
inline Vec3 normalized3(const Vec3& a) {
  return a * (1.0 / norm3(a));
}
inline Mat3 mul3(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      r(i, j) = (a(i, 0) * b(0, j) + a(i, 1) * b(1, j)) + a(i, 2) * b(2, j);
    }
  }
  return r;
}
inline Vec3 mulv(const Mat3& a, const Vec3& v) {
  return {(a(0, 0) * v.x() + a(0, 1) * v.y()) + a(0, 2) * v.z(),
          (a(1, 0) * v.x() + a(1, 1) * v.y()) + a(1, 2) * v.z(),
          (a(2, 0) * v.x() + a(2, 1) * v.y()) + a(2, 2) * v.z()};
}
// aᵀ v without forming the transpose.
inline Vec3 mulv_t(const Mat3& a, const Vec3& v) {
  return {(a(0, 0) * v.x() + a(1, 0) * v.y()) + a(2, 0) * v.z(),
          (a(0, 1) * v.x() + a(1, 1) * v.y()) + a(2, 1) * v.z(),
          (a(0, 2) * v.x() + a(1, 2) * v.y()) + a(2, 2) * v.z()};
}
inline Mat3 transpose3(const Mat3& a) {
  Mat3 t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      t(i, j) = a(j, i);
    }
  }
  return t;
}
inline Mat3 skew3(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(),  //
      v.z(), 0, -v.x(),   //
      -v.y(), v.x(), 0;
  return m;
}
// a ∘ b for poses (R_AB, p_AB) ∘ (R_BC, p_BC) = (R_AC, p_AC).
inline Pose compose(const Pose& ab, const Pose& bc) {
  return {mul3(ab.R, bc.R), mulv(ab.R, bc.p) + ab.p};
}
inline Pose invert(const Pose& ab) {
  return {transpose3(ab.R), -mulv_t(ab.R, ab.p)};
}
// ZYX Tait–Bryan angles of R (SPEC §1), bit-identical everywhere.
inline EulerZyx det_euler_from_rotation(const Mat3& R) {
  EulerZyx e;
  const double sp = -R(2, 0) > 1.0 ? 1.0 : (-R(2, 0) < -1.0 ? -1.0 : -R(2, 0));
  e.pitch_rad = det_asin(sp);
  e.roll_rad = det_atan2(R(2, 1), R(2, 2));
  e.yaw_rad = det_atan2(R(1, 0), R(0, 0));
  return e;
}

// R of ZYX Tait–Bryan angles (SPEC §1: R = Rz(yaw)·Ry(pitch)·Rx(roll)), bit-identical everywhere.
inline Mat3 det_rotation_from_euler(const EulerZyx& e) {
  const SinCos r = det_sincos(e.roll_rad), p = det_sincos(e.pitch_rad), y = det_sincos(e.yaw_rad);
  Mat3 R;
  R << y.cos * p.cos, y.cos * p.sin * r.sin - y.sin * r.cos, y.cos * p.sin * r.cos + y.sin * r.sin,
      y.sin * p.cos, y.sin * p.sin * r.sin + y.cos * r.cos, y.sin * p.sin * r.cos - y.cos * r.sin,
      -p.sin, p.cos * r.sin, p.cos * r.cos;
  return R;
}

}  // namespace deckhand::moire
