#pragma once
// Frames and attitude conventions of SPEC §1, in one place.
//
//   T  target: x forward (toward the printed front edge), y right, z down into the target;
//      origin at the target centre on its top surface.
//   B  body, FRD.      C  camera, OpenCV: x right, y down in the image, z along the optical axis.
//
// R_AB maps vectors in B to A (v_A = R_AB v_B); p_AB is B's origin in A. A reported pose is the
// body pose in T: p_TB [m] and R_TB as ZYX Tait–Bryan angles (yaw, then pitch, then roll).
// Value types; reentrant.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace deckhand {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct EulerZyx {
  double roll_rad = 0;
  double pitch_rad = 0;
  double yaw_rad = 0;
};

// R = Rz(yaw) · Ry(pitch) · Rx(roll).
Mat3 rotation_from_euler(const EulerZyx& e);
// Inverse of rotation_from_euler; pitch in [-π/2, π/2], roll and yaw in (-π, π].
EulerZyx euler_from_rotation(const Mat3& R);

struct Pose {
  Mat3 R = Mat3::Identity();  // R_AB
  Vec3 p = Vec3::Zero();      // p_AB
  Vec3 apply(const Vec3& v_B) const { return R * v_B + p; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  Pose operator*(const Pose& bc) const { return {R * bc.R, R * bc.p + p}; }
};

// Where the camera sits on the vehicle: the pose of C in B.
struct CameraMount {
  Pose body_from_camera;  // R_BC, p_BC
  // SPEC §1 default: looking straight down, image top toward the nose:
  // x_B = -y_C, y_B = x_C, z_B = z_C, at the CG.
  static CameraMount spec_default();
};

inline Pose camera_pose_in_target(const Pose& target_from_body, const CameraMount& mount) {
  return target_from_body * mount.body_from_camera;
}
inline Pose body_pose_in_target(const Pose& target_from_camera, const CameraMount& mount) {
  return target_from_camera * mount.body_from_camera.inverse();
}

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double d) {
  return d * (kPi / 180.0);
}
constexpr double rad_to_deg(double r) {
  return r * (180.0 / kPi);
}
// Wraps to (-π, π].
double wrap_pi(double a);

}  // namespace deckhand
