// LANDING_TARGET from a frame's target vector, in each autopilot's form.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "telemetry/landing_target.h"

namespace deckhand::telemetry {
namespace {

TEST(LandingTargetForms, ArduPilotAnglesPointAtTheTarget) {
  LandingTargetSettings c;
  const Vec3 t_B(0.4, -0.3, 1.2);
  LandingTarget m;
  ASSERT_TRUE(make_landing_target(t_B, 77, c, {}, m));
  EXPECT_EQ(m.frame, kMavFrameBodyFrd);
  EXPECT_EQ(m.position_valid, 0);
  EXPECT_EQ(m.time_usec, 77u);
  // AC_PrecLand: los_body = (-tan(angle_y), tan(angle_x), 1).
  const Vec3 los(-std::tan(m.angle_y), std::tan(m.angle_x), 1.0);
  EXPECT_LT((los.normalized() - t_B.normalized()).norm(), 1e-6);
  EXPECT_NEAR(m.distance, t_B.norm(), 1e-6);
  EXPECT_GT(m.size_x, 0.0F);
}

TEST(LandingTargetForms, ArduPilotPositionIsTheBodyVector) {
  LandingTargetSettings c;
  c.form = LandingTargetForm::kArduPilotPosition;
  LandingTarget m;
  ASSERT_TRUE(make_landing_target(Vec3(0.1, 0.2, 3.0), 1, c, {}, m));
  EXPECT_EQ(m.frame, kMavFrameBodyFrd);
  EXPECT_EQ(m.position_valid, 1);
  EXPECT_FLOAT_EQ(m.x, 0.1F);
  EXPECT_FLOAT_EQ(m.y, 0.2F);
  EXPECT_FLOAT_EQ(m.z, 3.0F);
  EXPECT_GT(m.distance, 0.0F);
}

TEST(LandingTargetForms, Px4IsTheTargetInLocalNed) {
  LandingTargetSettings c;
  c.form = LandingTargetForm::kPx4;
  VehicleInLocal v;
  v.R_NB = rotation_from_euler({0.0, 0.0, kPi / 2});  // heading east
  v.p_N = Vec3(10.0, 20.0, -5.0);
  LandingTarget m;
  // 1 m ahead of the nose (= east), 5 m below.
  ASSERT_TRUE(make_landing_target(Vec3(1.0, 0.0, 5.0), 1, c, v, m));
  EXPECT_EQ(m.frame, kMavFrameLocalNed);
  EXPECT_EQ(m.position_valid, 1);
  EXPECT_NEAR(m.x, 10.0, 1e-5);
  EXPECT_NEAR(m.y, 21.0, 1e-5);
  EXPECT_NEAR(m.z, 0.0, 1e-5);
}

TEST(LandingTargetForms, RefusesWhatNoAutopilotTakes) {
  LandingTargetSettings c;
  LandingTarget m;
  m.time_usec = 5;
  EXPECT_FALSE(make_landing_target(Vec3(0.0, 0.0, -1.0), 9, c, {}, m));  // above the camera
  EXPECT_FALSE(
      make_landing_target(Vec3(0.0, std::numeric_limits<double>::quiet_NaN(), 1.0), 9, c, {}, m));
  EXPECT_EQ(m.time_usec, 5u);  // untouched
}

TEST(LandingTargetForms, TargetInBodyFromAPose) {
  Pose p;
  p.R = rotation_from_euler({0.0, 0.0, kPi / 2});
  p.p = Vec3(1.0, 0.0, -2.0);  // 1 m north of the target, 2 m up, heading east
  const Vec3 t_B = target_in_body(p);
  // The target is 1 m south: to the right (+y) of a body facing east.
  EXPECT_NEAR(t_B(0), 0.0, 1e-12);
  EXPECT_NEAR(t_B(1), 1.0, 1e-12);
  EXPECT_NEAR(t_B(2), 2.0, 1e-12);
}

}  // namespace
}  // namespace deckhand::telemetry
