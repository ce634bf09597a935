#pragma once
// Frame mapping of a nested target (issue 20; SPEC §8, §9), family-independent: a pose measured
// on the inner marker (the body in the inner frame I) re-expressed in the outer target's frame
// T, covariance included, and the half turn of a marker that looks the same turned by 180°
// about its normal (the H).
//
// The inner frame lies in the plane of T turned about z_T (targets/nested_target.h), so the
// mapping is exact: position and its covariance rotate with R_TI; roll and pitch (ZYX) of
// R_TB = R_TI·R_IB are those of R_IB and the yaw gains the inner frame's yaw; their variances do
// not change. Free functions; reentrant; no allocation.
#include <Eigen/Core>

#include "geometry/pose.h"

namespace deckhand::nested {

using Mat6 = Eigen::Matrix<double, 6, 6>;

// T_TB = T_TM · T_MB and the 6×6 covariance (x, y, z, roll, pitch, yaw) of T_MB carried to T.
// `target_from_marker` must be a rotation about z (and a translation).
void map_to_target(const Pose& target_from_marker, Pose& pose, Mat6& covariance) noexcept;

// The twin of a pose measured on a marker with a half-turn symmetry: the body pose in M turned
// by π about z_M (x, y → −x, −y; yaw + π), covariance carried along.
void half_turn(Pose& pose_in_marker, Mat6& covariance) noexcept;

// Cosine-like agreement of two headings: > 0 when the body x axes of R_TB a and b, projected on
// the target plane, point within 90° of each other. Trigonometry-free (same bits everywhere).
double heading_agreement(const Mat3& R_a, const Mat3& R_b) noexcept;

}  // namespace deckhand::nested
