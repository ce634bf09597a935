#include "geometry/pose.h"

#include <algorithm>
#include <cmath>

namespace deckhand {

Mat3 rotation_from_euler(const EulerZyx& e) {
  const double cr = std::cos(e.roll_rad), sr = std::sin(e.roll_rad);
  const double cp = std::cos(e.pitch_rad), sp = std::sin(e.pitch_rad);
  const double cy = std::cos(e.yaw_rad), sy = std::sin(e.yaw_rad);
  Mat3 R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

EulerZyx euler_from_rotation(const Mat3& R) {
  EulerZyx e;
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  e.pitch_rad = std::asin(sp);
  e.roll_rad = std::atan2(R(2, 1), R(2, 2));
  e.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  return e;
}

CameraMount CameraMount::spec_default() {
  CameraMount m;
  m.body_from_camera.R << 0, -1, 0,  //
      1, 0, 0,                       //
      0, 0, 1;
  m.body_from_camera.p = Vec3::Zero();
  return m;
}

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace deckhand
