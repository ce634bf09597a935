#include "vision/nested/nested_frames.h"

namespace deckhand::nested {

void map_to_target(const Pose& target_from_marker, Pose& pose, Mat6& covariance) noexcept {
  pose = target_from_marker * pose;
  Mat6 J = Mat6::Identity();
  J.topLeftCorner<3, 3>() = target_from_marker.R;
  covariance = J * covariance * J.transpose();
}

void half_turn(Pose& pose, Mat6& covariance) noexcept {
  Mat3 Rz = Mat3::Identity();
  Rz(0, 0) = -1.0;
  Rz(1, 1) = -1.0;
  pose.R = Rz * pose.R;
  pose.p = Rz * pose.p;
  Mat6 J = Mat6::Identity();
  J(0, 0) = -1.0;
  J(1, 1) = -1.0;
  covariance = J * covariance * J.transpose();
}

double heading_agreement(const Mat3& R_a, const Mat3& R_b) noexcept {
  return R_a(0, 0) * R_b(0, 0) + R_a(1, 0) * R_b(1, 0);
}

}  // namespace deckhand::nested
