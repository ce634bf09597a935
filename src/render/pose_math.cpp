#include "render/pose_math.h"

#include <cmath>

#include "render/det_math.h"

namespace deckhand::render {

Quat quat_from_rotation(const Mat3& R) noexcept {
  const double tr = R(0, 0) + R(1, 1) + R(2, 2);
  Quat q;
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2.0;  // 4w
    q.w = 0.25 * s;
    q.x = (R(2, 1) - R(1, 2)) / s;
    q.y = (R(0, 2) - R(2, 0)) / s;
    q.z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const double s = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2)) * 2.0;  // 4x
    q.w = (R(2, 1) - R(1, 2)) / s;
    q.x = 0.25 * s;
    q.y = (R(0, 1) + R(1, 0)) / s;
    q.z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    const double s = std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2)) * 2.0;  // 4y
    q.w = (R(0, 2) - R(2, 0)) / s;
    q.x = (R(0, 1) + R(1, 0)) / s;
    q.y = 0.25 * s;
    q.z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1)) * 2.0;  // 4z
    q.w = (R(1, 0) - R(0, 1)) / s;
    q.x = (R(0, 2) + R(2, 0)) / s;
    q.y = (R(1, 2) + R(2, 1)) / s;
    q.z = 0.25 * s;
  }
  if (q.w < 0) {
    q = {-q.w, -q.x, -q.y, -q.z};
  }
  return q;
}

Mat3 rotation_from_quat(const Quat& q) noexcept {
  const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  const double w = q.w / n, x = q.x / n, y = q.y / n, z = q.z / n;
  Mat3 R;
  R(0, 0) = 1.0 - 2.0 * (y * y + z * z);
  R(0, 1) = 2.0 * (x * y - w * z);
  R(0, 2) = 2.0 * (x * z + w * y);
  R(1, 0) = 2.0 * (x * y + w * z);
  R(1, 1) = 1.0 - 2.0 * (x * x + z * z);
  R(1, 2) = 2.0 * (y * z - w * x);
  R(2, 0) = 2.0 * (x * z - w * y);
  R(2, 1) = 2.0 * (y * z + w * x);
  R(2, 2) = 1.0 - 2.0 * (x * x + y * y);
  return R;
}

Vec3 rotate(const Mat3& R, const Vec3& v) noexcept {
  return {R(0, 0) * v.x() + R(0, 1) * v.y() + R(0, 2) * v.z(),
          R(1, 0) * v.x() + R(1, 1) * v.y() + R(1, 2) * v.z(),
          R(2, 0) * v.x() + R(2, 1) * v.y() + R(2, 2) * v.z()};
}

Vec3 rotate_transposed(const Mat3& R, const Vec3& v) noexcept {
  return {R(0, 0) * v.x() + R(1, 0) * v.y() + R(2, 0) * v.z(),
          R(0, 1) * v.x() + R(1, 1) * v.y() + R(2, 1) * v.z(),
          R(0, 2) * v.x() + R(1, 2) * v.y() + R(2, 2) * v.z()};
}

Pose compose(const Pose& a, const Pose& b) noexcept {
  Pose c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      c.R(i, j) = a.R(i, 0) * b.R(0, j) + a.R(i, 1) * b.R(1, j) + a.R(i, 2) * b.R(2, j);
    }
  }
  const Vec3 rb = rotate(a.R, b.p);
  c.p = Vec3(rb.x() + a.p.x(), rb.y() + a.p.y(), rb.z() + a.p.z());
  return c;
}

Pose interpolate(const Pose& a, const Pose& b, double s) noexcept {
  Quat qa = quat_from_rotation(a.R);
  Quat qb = quat_from_rotation(b.R);
  if (qa.w * qb.w + qa.x * qb.x + qa.y * qb.y + qa.z * qb.z < 0) {
    qb = {-qb.w, -qb.x, -qb.y, -qb.z};
  }
  const Quat q{qa.w + s * (qb.w - qa.w), qa.x + s * (qb.x - qa.x), qa.y + s * (qb.y - qa.y),
               qa.z + s * (qb.z - qa.z)};
  Pose p;
  p.R = rotation_from_quat(q);
  p.p = Vec3(a.p.x() + s * (b.p.x() - a.p.x()), a.p.y() + s * (b.p.y() - a.p.y()),
             a.p.z() + s * (b.p.z() - a.p.z()));
  return p;
}

Mat3 rotation_from_euler_det(const EulerZyx& e) noexcept {
  const double cr = det::cos(e.roll_rad), sr = det::sin(e.roll_rad);
  const double cp = det::cos(e.pitch_rad), sp = det::sin(e.pitch_rad);
  const double cy = det::cos(e.yaw_rad), sy = det::sin(e.yaw_rad);
  Mat3 R;
  R(0, 0) = cy * cp;
  R(0, 1) = cy * sp * sr - sy * cr;
  R(0, 2) = cy * sp * cr + sy * sr;
  R(1, 0) = sy * cp;
  R(1, 1) = sy * sp * sr + cy * cr;
  R(1, 2) = sy * sp * cr - cy * sr;
  R(2, 0) = -sp;
  R(2, 1) = cp * sr;
  R(2, 2) = cp * cr;
  return R;
}

Pose pose_from_xyz_rpy_deg(double x_m, double y_m, double z_m, double roll_deg, double pitch_deg,
                           double yaw_deg) noexcept {
  Pose p;
  p.R = rotation_from_euler_det({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)});
  p.p = Vec3(x_m, y_m, z_m);
  return p;
}

}  // namespace deckhand::render
