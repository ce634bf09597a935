// The deck-plane fit: exact on noise-free frames, robust to outliers, agreeing with an
// independent SVD plane fit, honest covariance, no allocation, bad frames reported.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "core/alloc_counter.h"
#include "render/depth_renderer.h"
#include "render/random.h"
#include "tests/unit/tof/tof_scenes.h"
#include "vision/tof/deck_plane.h"

namespace deckhand::tof {
namespace {

using test::body_over_deck;

struct Scene {
  DepthCamera cam = test::pmd();
  HMarkerTarget h = test::h1();
  CameraMount mount = CameraMount::spec_default();
  render::DepthRenderer renderer{cam};
};

render::DepthRenderRequest request(const Pose& body, std::uint64_t seed, bool noise = true) {
  render::DepthRenderRequest r;
  r.target_from_body = body;
  r.seed = seed;
  r.scene.noise = noise;
  return r;
}

TEST(DeckPlane, NoiseFreeFramesGiveThePose) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  for (const auto& [h, roll, pitch] :
       {std::tuple{0.3, 0.0, 0.0}, std::tuple{1.0, 6.0, -4.0}, std::tuple{1.8, -12.0, 10.0}}) {
    const Pose body = body_over_deck(0.02, -0.03, h, roll, pitch, 40.0);
    const auto frame = s.renderer.render(request(body, 1, false));
    const auto roi = roi_from_marker(s.cam, s.mount, body, s.h);
    ASSERT_TRUE(roi);
    const DeckPlane p = fit.fit(frame, *roi);
    ASSERT_TRUE(p.ok()) << to_string(p.status);
    EXPECT_NEAR(p.height_m, h, 2e-4);
    EXPECT_NEAR(rad_to_deg(p.roll_rad), roll, 0.02);
    EXPECT_NEAR(rad_to_deg(p.pitch_rad), pitch, 0.02);
    EXPECT_EQ(p.inliers, p.valid_points);
    EXPECT_LT(p.rms_m, 1e-4);  // quantisation only (0.1 mm counts)
  }
}

TEST(DeckPlane, RangeAlongTheOpticalAxis) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  const Pose body = body_over_deck(0, 0, 1.2, 8.0, -5.0, 0.0);
  const render::DepthRenderRequest req = request(body, 1, false);
  const auto frame = s.renderer.render(req);
  const DeckPlane p = fit.fit(frame, DepthRoi::window(165, 120, 0.5));
  ASSERT_TRUE(p.ok());
  // The renderer's exact deck distance along the principal ray (radial camera: that ray's
  // length is the distance along the axis).
  const auto& k = s.cam.model.intrinsics();
  EXPECT_NEAR(p.range_along_axis_m, s.renderer.deck_depth_m(req, k.cx, k.cy), 2e-4);
}

// Against an independent fit: the plane through the same inliers by the SVD of the centred
// point matrix (Eigen's JacobiSVD, not the eigen-solver deck_plane uses), on a camera with depth-
// independent noise so that the weights are all equal.
TEST(DeckPlane, AgreesWithSvdFit) {
  Scene s;
  s.cam.noise_sigma_quad_per_m = 0.0;
  s.cam.noise_sigma0_m = 0.004;
  const render::DepthRenderer r(s.cam);
  DeckPlaneSettings settings;
  settings.coherent_passes = 0;  // the band alone selects the inliers
  DeckPlaneFitter fit(s.cam, s.mount, settings);
  const Pose body = body_over_deck(0.0, 0.0, 1.0, 7.0, 3.0, 10.0);
  const auto frame = r.render(request(body, 5));
  const DepthRoi roi = DepthRoi::window(165, 120, 0.6);
  const DeckPlane p = fit.fit(frame, roi);
  ASSERT_TRUE(p.ok());
  // Same points and inlier band as the fitter.
  std::vector<Vec3> pts;
  int x0, y0, x1, y1;
  roi.bounds(165, 120, x0, y0, x1, y1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::uint16_t c = frame[static_cast<std::size_t>(y * 165 + x)];
      if (!roi.contains(x, y) || c == 0) {
        continue;
      }
      const Vec2 xn = *s.cam.model.undistort_pixel(Vec2(x, y));
      const Vec3 q = c * s.cam.scale_m * Vec3(xn.x(), xn.y(), 1.0).normalized();
      const double band = 3.0 * (0.004 + s.cam.scale_m);
      if (std::abs(p.normal_D.dot(q) - p.distance_D_m) <= band) {
        pts.push_back(q);
      }
    }
  }
  ASSERT_EQ(static_cast<int>(pts.size()), p.inliers);
  Eigen::MatrixXd A(pts.size(), 3);
  Vec3 mean = Vec3::Zero();
  for (const Vec3& q : pts) {
    mean += q;
  }
  mean /= static_cast<double>(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(static_cast<Eigen::Index>(i)) = (pts[i] - mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  Vec3 n = svd.matrixV().col(2);
  if (n.dot(mean) < 0) {
    n = -n;
  }
  EXPECT_LT(std::acos(std::min(1.0, n.dot(p.normal_D))), 1e-9);
  EXPECT_NEAR(n.dot(mean), p.distance_D_m, 1e-9);
}

TEST(DeckPlane, RobustToOutliers) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  const Pose body = body_over_deck(0.0, 0.0, 1.0, -5.0, 9.0, 0.0);
  auto frame = s.renderer.render(request(body, 2));
  // 35 % of the pixels replaced by clutter between the camera and the deck (a hand, a rope).
  render::Xoshiro256 rng(9);
  for (auto& c : frame) {
    if (rng.uniform() < 0.35) {
      c = static_cast<std::uint16_t>(rng.uniform(0.15, 0.9) / s.cam.scale_m);
    }
  }
  const DeckPlane p = fit.fit(frame, DepthRoi::window(165, 120, 0.7));
  ASSERT_TRUE(p.ok()) << to_string(p.status);
  EXPECT_NEAR(rad_to_deg(p.roll_rad), -5.0, 0.3);
  EXPECT_NEAR(rad_to_deg(p.pitch_rad), 9.0, 0.3);
  EXPECT_NEAR(p.height_m, 1.0, 0.005);
  EXPECT_NEAR(static_cast<double>(p.inliers) / p.valid_points, 0.65, 0.03);
}

// The reported covariance matches the scatter of repeated fits (same pose, new noise).
TEST(DeckPlane, CovarianceMatchesRepeatedFits) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  const Pose body = body_over_deck(0.0, 0.0, 1.5, 4.0, -3.0, 20.0);
  const auto roi = roi_from_marker(s.cam, s.mount, body, s.h);
  ASSERT_TRUE(roi);
  constexpr int kRuns = 120;
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero(), predicted = Vec3::Zero();
  for (int i = 0; i < kRuns; ++i) {
    render::DepthRenderRequest req = request(body, 100 + static_cast<std::uint64_t>(i));
    req.scene.supersample = 1;
    const DeckPlane p = fit.fit(s.renderer.render(req), *roi);
    ASSERT_TRUE(p.ok());
    const Vec3 x(p.height_m, p.roll_rad, p.pitch_rad);
    sum += x;
    sum2 += x.cwiseProduct(x);
    predicted += p.covariance.diagonal().cwiseSqrt();
  }
  const Vec3 mean = sum / kRuns;
  const Vec3 sd = (sum2 / kRuns - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
  predicted /= kRuns;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(sd(i), 0.6 * predicted(i)) << i;
    EXPECT_LT(sd(i), 1.6 * predicted(i)) << i;
  }
}

TEST(DeckPlane, FitDoesNotAllocate) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  const Pose body = body_over_deck(0.0, 0.0, 1.0, 3.0, 2.0, 0.0);
  const auto frame = s.renderer.render(request(body, 1));
  const auto roi = roi_from_marker(s.cam, s.mount, body, s.h);
  ASSERT_TRUE(roi);
  (void)fit.fit(frame, *roi);
  ASSERT_TRUE(allocation_counter_active());
  AllocationScope scope;
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(fit.fit(frame, *roi).ok());
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(DeckPlane, BadFramesAreReported) {
  Scene s;
  DeckPlaneFitter fit(s.cam, s.mount);
  const DepthRoi all = DepthRoi::window(165, 120, 1.0);
  std::vector<std::uint16_t> frame(10);
  EXPECT_EQ(fit.fit(frame, all).status, DeckPlaneStatus::kBadFrame);
  frame.assign(165 * 120, 0);
  EXPECT_EQ(fit.fit(frame, all).status, DeckPlaneStatus::kTooFewPoints);
  EXPECT_EQ(fit.fit(frame, DepthRoi{}).status, DeckPlaneStatus::kTooFewPoints);
  // Uniform garbage: whatever plane wins holds far less than half of the points.
  render::Xoshiro256 rng(1);
  for (auto& c : frame) {
    c = static_cast<std::uint16_t>(rng.next() & 0xffff);
  }
  EXPECT_EQ(fit.fit(frame, all).status, DeckPlaneStatus::kNoConsensus);
}

TEST(DeckPlane, Deterministic) {
  Scene s;
  const Pose body = body_over_deck(0.1, 0.0, 0.7, -2.0, 6.0, 0.0);
  const auto frame = s.renderer.render(request(body, 8));
  DeckPlaneFitter a(s.cam, s.mount), b(s.cam, s.mount);
  const DepthRoi roi = DepthRoi::window(165, 120, 0.8);
  const DeckPlane pa = a.fit(frame, roi), pb = b.fit(frame, roi);
  EXPECT_EQ(pa.roll_rad, pb.roll_rad);
  EXPECT_EQ(pa.pitch_rad, pb.pitch_rad);
  EXPECT_EQ(pa.height_m, pb.height_m);
  EXPECT_EQ(pa.inliers, pb.inliers);
}

TEST(DepthRoi, MarkerRegionAroundTheProjectedCentre) {
  Scene s;
  const Pose body = body_over_deck(0.1, -0.05, 1.0, 3.0, -2.0, 25.0);
  const auto roi = roi_from_marker(s.cam, s.mount, body, s.h);
  ASSERT_TRUE(roi);
  const Pose D_T = (camera_pose_in_target(body, s.mount) * s.cam.main_from_depth).inverse();
  const Vec2 centre = *s.cam.model.project(D_T.apply(Vec3::Zero()));
  EXPECT_TRUE(roi->contains(centre.x(), centre.y()));
  const Vec2 outside = *s.cam.model.project(D_T.apply(Vec3(0.45, 0.0, 0.0)));
  EXPECT_FALSE(roi->contains(outside.x(), outside.y()));
  const auto grown = roi_from_marker(s.cam, s.mount, body, s.h, 1.0, 60.0);
  EXPECT_TRUE(grown->contains(outside.x(), outside.y()));
  // Behind the depth camera: no region.
  EXPECT_FALSE(roi_from_marker(s.cam, s.mount, body_over_deck(0, 0, -1.0, 0, 0, 0), s.h));
  // Row spans select exactly the pixels contains() accepts.
  for (const DepthRoi& r : {*roi, DepthRoi::window(165, 120, 0.5), *grown}) {
    int inside = 0;
    for (int y = 0; y < 120; ++y) {
      int a, b;
      r.row_span(y, 165, a, b);
      for (int x = 0; x < 165; ++x) {
        ASSERT_EQ(r.contains(x, y), x >= a && x <= b) << x << "," << y;
        inside += r.contains(x, y) ? 1 : 0;
      }
    }
    EXPECT_GT(inside, 500);
  }
  // Far outside the image, or not finite: an empty box, no overflow.
  DepthRoi far;
  far.vertices[0] = Vec2(-1e12, -1e12);
  far.vertices[1] = Vec2(1e12, -1e12);
  far.vertices[2] = Vec2(1e12, 1e12);
  far.count = 3;
  int x0, y0, x1, y1;
  far.bounds(165, 120, x0, y0, x1, y1);
  EXPECT_EQ(x0, 0);
  EXPECT_EQ(x1, 164);
  EXPECT_EQ(y1, 119);
  far.vertices[1] = Vec2(std::nan(""), 0.0);
  far.bounds(165, 120, x0, y0, x1, y1);
  EXPECT_LT(x1, x0);
}

}  // namespace
}  // namespace deckhand::tof
