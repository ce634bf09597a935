#pragma once
// Pose arithmetic for the renderer written out in scalar operations with a fixed evaluation
// order, so poses (and everything rendered from them) are bit-identical across architectures
// whatever Eigen's vectorisation does. Angles go through det_math, not libm.
//
// Reentrant (pure functions on value types).
#include "geometry/pose.h"

namespace deckhand::render {

struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};

// Unit quaternion of a rotation matrix (Shepperd's method; w >= 0).
Quat quat_from_rotation(const Mat3& R) noexcept;
Mat3 rotation_from_quat(const Quat& q) noexcept;

// a·b (poses compose like transforms: (A←B)·(B←C) = A←C).
Pose compose(const Pose& a, const Pose& b) noexcept;
// R·v and Rᵀ·v in a fixed order.
Vec3 rotate(const Mat3& R, const Vec3& v) noexcept;
Vec3 rotate_transposed(const Mat3& R, const Vec3& v) noexcept;

// Constant-velocity interpolation: s = 0 → a, s = 1 → b, other s extrapolate. Position is
// linear, rotation normalised-linear in the quaternion (exact to O(angle³), far below anything
// visible for the rotation within one exposure).
Pose interpolate(const Pose& a, const Pose& b, double s) noexcept;

// SPEC §1 ZYX Tait–Bryan angles (R = Rz(yaw)·Ry(pitch)·Rx(roll)) with det::sin/cos.
Mat3 rotation_from_euler_det(const EulerZyx& e) noexcept;
// Body pose in T from the CSV/command-line units: metres and degrees.
Pose pose_from_xyz_rpy_deg(double x_m, double y_m, double z_m, double roll_deg, double pitch_deg,
                           double yaw_deg) noexcept;

}  // namespace deckhand::render
