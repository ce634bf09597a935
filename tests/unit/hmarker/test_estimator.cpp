// HMarkerEstimator behaviour on renderer frames: pose, flags, yaw half-turn handling, the affine
// gate, bad input, determinism, no allocation per frame, both modes, pixel formats.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/alloc_counter.h"
#include "core/log.h"
#include "evaluate.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

namespace deckhand::hmarker {
namespace {

using test::Scenes;

Scenes& scenes() {
  static Scenes s(DECKHAND_SOURCE_DIR);
  return s;
}

render::RenderRequest request(double h, double roll_deg, double pitch_deg, double yaw_deg,
                              double x = 0.02, double y = -0.01) {
  render::RenderRequest r;
  r.target_from_body.R =
      rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)});
  r.target_from_body.p = r.target_from_body.R * Vec3(x, y, -h);
  r.seed = 3;
  return r;
}

std::vector<std::uint8_t> render(const render::RenderRequest& r) {
  return scenes().renderer[0]->render(r);
}

ImageView grey(const std::vector<std::uint8_t>& img) {
  return make_view(img, PixelFormat::kGrey, 752, 480);
}

TEST(HMarkerEstimator, MeasuresACleanFrame) {
  HMarkerEstimator est(scenes().camera, scenes().target);
  const auto req = request(1.8, 6, -4, 30);
  const auto img = render(req);
  const VisionMeasurement m = est.process(grey(img), 7, 123);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.frame, 7u);
  EXPECT_EQ(m.t_capture_ns, 123);
  const auto e = test::pose_error(m.target_from_body, req.target_from_body);
  EXPECT_LT(std::abs(e.x_m), 0.003);
  EXPECT_LT(std::abs(e.y_m), 0.003);
  EXPECT_LT(std::abs(e.z_m), 0.003);
  EXPECT_LT(std::abs(rad_to_deg(e.roll_rad)), 0.1);
  EXPECT_LT(std::abs(rad_to_deg(e.pitch_rad)), 0.1);
  EXPECT_LT(std::abs(rad_to_deg(e.yaw_rad)), 0.05);
  EXPECT_TRUE(m.flags & kFlagAttitudeFromVision);
  EXPECT_TRUE(m.flags & kFlagYawAmbiguous);  // nothing anchors the half turn yet
  // The covariance is the estimator's own figure: positive, and not wildly off the error.
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(m.covariance(k, k), 0.0);
  }
  EXPECT_LT(std::sqrt(m.covariance(2, 2)), 0.01);
  EXPECT_EQ(est.extra_column_names().size(), static_cast<std::size_t>(kExCount));
  EXPECT_EQ(est.extra_column_names()[kExSigma], "sigma_px");
}

TEST(HMarkerEstimator, MarkerFreeDeckIsLost) {
  HMarkerEstimator est(scenes().camera, scenes().target);
  auto req = request(1.6, 3, 2, 10);
  req.h.draw_marker = false;  // the ring alone: no H, no pose
  req.h.clutter_count = 16;
  const auto img = render(req);
  const VisionMeasurement m = est.process(grey(img), 0, 0);
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(m.status, VisionStatus::kLost);
}

TEST(HMarkerEstimator, HalfTurnFollowsContinuityThroughAFullTurn) {
  HMarkerEstimator est(scenes().camera, scenes().target);
  double prev = 0;
  int ok = 0;
  for (int i = 0; i < 13; ++i) {
    const double yaw = -170 + 30.0 * i;  // wraps through ±180°, past the default choice
    const auto img = render(request(1.7, 2, -3, yaw));
    // 30° per 0.2 s (150 °/s) is inside the default motion bounds (200 °/s): continuity holds.
    // (30° per 50 ms would break them and drop the history: test_hmarker_integrity.)
    const VisionMeasurement m = est.process(grey(img), i, i * 200'000'000LL);
    ASSERT_TRUE(m.ok()) << i;
    const double out = euler_from_rotation(m.target_from_body.R).yaw_rad;
    if (i > 0) {
      EXPECT_TRUE(m.flags & kFlagYawFromContinuity) << i;
      EXPECT_NEAR(rad_to_deg(wrap_pi(out - prev)), 30.0, 1.0) << i;  // no half-turn jump
    }
    prev = out;
    ++ok;
  }
  EXPECT_EQ(ok, 13);
}

TEST(HMarkerEstimator, DeckHeadingAndImuGiveTheAbsoluteYaw) {
  HMarkerSettings s;
  s.deck_yaw_rad = deg_to_rad(25);
  HMarkerEstimator est(scenes().camera, scenes().target, s);
  const double yaw = 140;  // the default (−90°, 90°] choice would be the twin at −40°
  const auto req = request(1.9, -5, 4, yaw);
  const auto img = render(req);
  est.set_attitude_hint({0.0, 0.0, deg_to_rad(yaw + 25 + 3)}, 1000);  // IMU 3° off
  const VisionMeasurement m = est.process(grey(img), 0, 1000);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m.flags & kFlagYawFromImu);
  EXPECT_FALSE(m.flags & kFlagYawAmbiguous);
  EXPECT_NEAR(rad_to_deg(euler_from_rotation(m.target_from_body.R).yaw_rad), yaw, 0.1);
  EXPECT_NEAR(m.target_from_body.p.x(), req.target_from_body.p.x(), 0.003);
}

TEST(HMarkerEstimator, ImuHeadingChangeBridgesALoss) {
  HMarkerEstimator est(scenes().camera, scenes().target);
  const auto a = render(request(1.8, 0, 0, 60));
  est.set_attitude_hint({0, 0, deg_to_rad(10)}, 0);
  VisionMeasurement m = est.process(grey(a), 0, 0);
  ASSERT_TRUE(m.ok());
  const double first = euler_from_rotation(m.target_from_body.R).yaw_rad;
  // 3 s later (continuity has lapsed) the vehicle has turned by +150° per the IMU.
  const std::int64_t t = 3'000'000'000LL;
  const double yaw2 = rad_to_deg(first) + 150;
  const auto b = render(request(1.8, 0, 0, yaw2));
  est.set_attitude_hint({0, 0, deg_to_rad(10 + 150)}, t);
  m = est.process(grey(b), 1, t);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m.flags & kFlagYawFromImu);
  EXPECT_FALSE(m.flags & kFlagYawFromContinuity);
  EXPECT_NEAR(
      rad_to_deg(wrap_pi(euler_from_rotation(m.target_from_body.R).yaw_rad - deg_to_rad(yaw2))),
      0.0, 0.2);
}

TEST(HMarkerEstimator, AffineGateReportsLevelForAnUndeformedView) {
  HMarkerSettings s;
  s.attitude_gate = AttitudeGate::kAffine;
  HMarkerEstimator est(scenes().camera, scenes().target, s);
  // Level relative to the deck: the 4-DoF path reports exactly zero roll and pitch.
  VisionMeasurement m = est.process(grey(render(request(1.5, 0, 0, 20, 0, 0))), 0, 0);
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(m.flags & kFlagAttitudeFromVision);
  const EulerZyx e = euler_from_rotation(m.target_from_body.R);
  EXPECT_NEAR(e.roll_rad, 0.0, 1e-9);
  EXPECT_NEAR(e.pitch_rad, 0.0, 1e-9);
  EXPECT_LT(std::abs(m.extra[kExAffineA]), s.affine_shear_threshold);
  // Tilted by 12°: the pattern is visibly sheared, PnP measures the attitude.
  est.reset();
  m = est.process(grey(render(request(1.5, 12, 0, 20, 0, 0))), 1, 0);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m.flags & kFlagAttitudeFromVision);
  EXPECT_NEAR(rad_to_deg(euler_from_rotation(m.target_from_body.R).roll_rad), 12.0, 0.2);
}

TEST(HMarkerEstimator, BadFramesAreRejectedCountedAndLogged) {
  HMarkerEstimator est(scenes().camera, scenes().target);
  std::FILE* sink = std::tmpfile();
  LogDrain drain({}, sink);
  LogChannel& ch = drain.make_channel("vision");
  est.set_log_channel(&ch);
  std::vector<std::uint8_t> small(640 * 480, 0);
  VisionMeasurement m = est.process(make_view(small, PixelFormat::kGrey, 640, 480), 5, 0);
  EXPECT_FALSE(m.ok());
  m = est.process(ImageView{}, 6, 0);
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(est.stats().bad_frames, 2u);
  EXPECT_EQ(drain.drain(), 2u);
  std::fclose(sink);
}

TEST(HMarkerEstimator, SameFramesSameOutput) {
  HMarkerEstimator a(scenes().camera, scenes().target), b(scenes().camera, scenes().target);
  for (int i = 0; i < 3; ++i) {
    const auto img = render(request(1.4 + 0.3 * i, 3 * i, -2, 50 * i));
    const VisionMeasurement ma = a.process(grey(img), i, i);
    const VisionMeasurement mb = b.process(grey(img), i, i);
    ASSERT_TRUE(ma.ok());
    EXPECT_EQ(ma.flags, mb.flags);
    EXPECT_EQ(std::memcmp(ma.target_from_body.R.data(), mb.target_from_body.R.data(), 9 * 8), 0);
    EXPECT_EQ(std::memcmp(ma.target_from_body.p.data(), mb.target_from_body.p.data(), 3 * 8), 0);
  }
}

TEST(HMarkerEstimator, NoAllocationPerFrameInAnyPath) {
  ASSERT_TRUE(allocation_counter_active());
  std::vector<std::vector<std::uint8_t>> imgs;
  imgs.push_back(render(request(1.8, 5, -5, 10)));
  imgs.push_back(render(request(1.75, 5, -4, 14)));
  auto free_req = request(1.8, 5, -5, 10);
  free_req.h.draw_marker = false;
  free_req.h.clutter_count = 12;
  imgs.push_back(render(free_req));
  auto occ = request(2.2, -8, 3, 100);
  occ.h.occluders = test::make_occluders(0.25, 9, scenes().target);
  occ.h.occluder_height_m = 0.05;
  imgs.push_back(render(occ));
  for (HMarkerMode mode : {HMarkerMode::kLines, HMarkerMode::kCorners}) {
    HMarkerSettings s;
    s.mode = mode;
    HMarkerEstimator est(scenes().camera, scenes().target, s);
    est.process(grey(imgs[0]), 0, 0);  // warm-up
    AllocationScope scope;
    int ok = 0;
    for (int round = 0; round < 2; ++round) {
      for (std::size_t i = 0; i < imgs.size(); ++i) {
        est.set_attitude_hint({0.01, -0.02, 0.3}, static_cast<std::int64_t>(i) * 50'000'000);
        ok += est.process(grey(imgs[i]), i, static_cast<std::int64_t>(i) * 50'000'000).ok();
      }
    }
    EXPECT_EQ(scope.allocations(), 0u) << to_string(mode);
    EXPECT_GE(ok, mode == HMarkerMode::kLines ? 6 : 4) << to_string(mode);
  }
}

TEST(HMarkerEstimator, CornersBaselineMeasuresACleanFrame) {
  HMarkerSettings s;
  s.mode = HMarkerMode::kCorners;
  HMarkerEstimator est(scenes().camera, scenes().target, s);
  const auto req = request(1.5, 4, 6, -35);
  const VisionMeasurement m = est.process(grey(render(req)), 0, 0);
  ASSERT_TRUE(m.ok());
  const auto e = test::pose_error(m.target_from_body, req.target_from_body);
  EXPECT_LT(std::hypot(e.x_m, e.y_m), 0.03);
  EXPECT_LT(std::abs(rad_to_deg(e.yaw_rad)), 0.5);
  EXPECT_EQ(m.extra[kExPath], 10.0);
}

TEST(HMarkerEstimator, YuyvAndRgbFramesUseTheirLuma) {
  const auto req = request(1.6, 2, 3, 70);
  for (PixelFormat f : {PixelFormat::kYuyv, PixelFormat::kRgb24}) {
    CameraFile cam = scenes().camera;
    cam.model.set_pixel_format(f);
    render::Renderer r(cam, scenes().target_file);
    const auto img = r.render(req);
    HMarkerEstimator est(cam, scenes().target);
    const VisionMeasurement m = est.process(make_view(img, f, 752, 480), 0, 0);
    ASSERT_TRUE(m.ok()) << to_string(f);
    const auto e = test::pose_error(m.target_from_body, req.target_from_body);
    EXPECT_LT(std::abs(e.z_m), 0.005) << to_string(f);
  }
}

}  // namespace
}  // namespace deckhand::hmarker
