#include <gtest/gtest.h>

#include "geometry/pose.h"

namespace deckhand {
namespace {

TEST(Pose, EulerRoundTrip) {
  for (double roll : {-0.5, 0.0, 0.3}) {
    for (double pitch : {-1.2, 0.0, 0.7}) {
      for (double yaw : {-3.0, -1.0, 0.0, 2.5}) {
        const EulerZyx e = euler_from_rotation(rotation_from_euler({roll, pitch, yaw}));
        EXPECT_NEAR(e.roll_rad, roll, 1e-12);
        EXPECT_NEAR(e.pitch_rad, pitch, 1e-12);
        EXPECT_NEAR(e.yaw_rad, yaw, 1e-12);
      }
    }
  }
}

TEST(Pose, ZyxOrderIsYawThenPitchThenRoll) {
  // Yaw 90° turns the nose (x_B) to +y_T; a subsequent pitch of 90° (nose up in FRD is
  // positive pitch) points the nose along -z_T, i.e. up, away from the target.
  const Mat3 R = rotation_from_euler({0.0, kPi / 2, kPi / 2});
  const Vec3 nose = R * Vec3::UnitX();
  EXPECT_NEAR(nose.z(), -1.0, 1e-12);
  const Vec3 right = R * Vec3::UnitY();
  EXPECT_NEAR(right.x(), -1.0, 1e-12);  // after yaw 90°, the right wing points to -x_T
}

TEST(Pose, DefaultMountLooksDownWithImageTopToTheNose) {
  const CameraMount m = CameraMount::spec_default();
  const Mat3& R_BC = m.body_from_camera.R;
  EXPECT_TRUE((R_BC * Vec3::UnitZ()).isApprox(Vec3::UnitZ()));   // optical axis = body down
  EXPECT_TRUE((R_BC * -Vec3::UnitY()).isApprox(Vec3::UnitX()));  // image top = nose
  EXPECT_TRUE((R_BC * Vec3::UnitX()).isApprox(Vec3::UnitY()));   // image right = right wing
  // Hovering level 0.5 m above the centre: the target origin is 0.5 m down the optical axis.
  Pose T_B;
  T_B.p = Vec3(0, 0, -0.5);
  const Pose T_C = camera_pose_in_target(T_B, m);
  const Vec3 origin_in_C = T_C.inverse().apply(Vec3::Zero());
  EXPECT_TRUE(origin_in_C.isApprox(Vec3(0, 0, 0.5)));
  EXPECT_TRUE(body_pose_in_target(T_C, m).p.isApprox(T_B.p));
}

TEST(Pose, WrapPi) {
  EXPECT_NEAR(wrap_pi(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_pi(0.5 - 4 * kPi), 0.5, 1e-12);
}

}  // namespace
}  // namespace deckhand
