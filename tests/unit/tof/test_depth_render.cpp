// The depth renderer against closed-form geometry: the deck's depth per pixel, the noise it adds,
// flying pixels at the deck's edge, dropouts, the valid band, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "render/depth_renderer.h"
#include "tests/unit/tof/tof_scenes.h"

namespace deckhand::render {
namespace {

using tof::test::body_over_deck;

DepthRenderRequest level_at(double height_m) {
  DepthRenderRequest r;
  r.target_from_body = body_over_deck(0, 0, height_m, 0, 0, 0);
  r.scene.noise = false;
  r.scene.supersample = 1;
  return r;
}

TEST(DepthRender, LevelDeckIsExact) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  const DepthRenderRequest req = level_at(1.0);
  const auto f = r.render(req);
  const CameraModel& m = cam.model;
  const Vec3 o_T =
      camera_pose_in_target(req.target_from_body, req.mount)
          .apply(cam.main_from_depth.p);  // the depth camera's centre, 1 m above the deck
  ASSERT_NEAR(o_T.z(), -1.0, 1e-12);
  int checked = 0;
  for (int v = 0; v < m.height(); v += 7) {
    for (int u = 0; u < m.width(); u += 7) {
      const Vec2 xn = *m.undistort_pixel(Vec2(u, v));
      const double radial = std::sqrt(xn.squaredNorm() + 1.0);  // z = 1 m: t = 1 along (x, y, 1)
      const std::uint16_t c = f[static_cast<std::size_t>(v * m.width() + u)];
      EXPECT_NEAR(c * cam.scale_m, radial, cam.scale_m / 2 + 1e-12) << u << "," << v;
      EXPECT_NEAR(r.deck_depth_m(req, u, v), radial, 1e-12);
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(DepthRender, ZDepthCameraReportsPlaneDistance) {
  DepthCamera cam = tof::test::pmd();
  cam.kind = DepthKind::kZ;
  cam.main_from_depth = Pose{};
  const DepthRenderer r(cam);
  const auto f = r.render(level_at(0.8));
  for (const std::uint16_t c : f) {
    ASSERT_NEAR(c * cam.scale_m, 0.8, cam.scale_m / 2 + 1e-12);
  }
}

TEST(DepthRender, NoiseFollowsTheCameraModel) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  for (const double h : {0.5, 2.0}) {
    DepthRenderRequest req = level_at(h);
    req.scene.noise = true;
    req.scene.deck_half_size_m = 3.0;  // the whole view on the deck
    req.seed = 11;
    const auto f = r.render(req);
    double s2 = 0;
    int n = 0;
    for (int v = 0; v < cam.model.height(); ++v) {
      for (int u = 0; u < cam.model.width(); ++u) {
        const double truth = r.deck_depth_m(req, u, v);
        const double e =
            f[static_cast<std::size_t>(v * cam.model.width() + u)] * cam.scale_m - truth;
        s2 += e * e / (cam.noise_sigma_m(truth) * cam.noise_sigma_m(truth));
        ++n;
      }
    }
    // Unit-variance normalised errors (quantisation adds 1/12 count² — negligible here).
    EXPECT_NEAR(std::sqrt(s2 / n), 1.0, 0.03) << "height " << h;
  }
}

TEST(DepthRender, FlyingPixelsAtTheDeckEdge) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  DepthRenderRequest req = level_at(1.5);
  // The edges in view, at an angle to the pixel grid so that pixels straddle them by every
  // fraction.
  req.target_from_body.R = rotation_from_euler({0.0, 0.0, deg_to_rad(20.0)});
  req.scene.deck_half_size_m = 0.3;
  req.scene.supersample = 4;
  DepthRenderStats st;
  const auto f = r.render(req, &st);
  EXPECT_GT(st.flying_pixels, 20);
  EXPECT_GT(st.deck_pixels, 1000);
  // Every pixel is on the deck (1.5 to 1.6 m along its ray), on the floor (2.5 m and beyond) or
  // in between; the in-between ones are the flying pixels, along the square's outline.
  int between = 0;
  for (const std::uint16_t c : f) {
    const double d = c * cam.scale_m;
    if (d > 1.65 && d < 2.45) {
      ++between;
    }
  }
  EXPECT_GT(between, 0);
  EXPECT_LE(between, st.flying_pixels + 50);
  // Without supersampling a pixel is one ray: nothing flies.
  req.scene.supersample = 1;
  (void)r.render(req, &st);
  EXPECT_EQ(st.flying_pixels, 0);
}

TEST(DepthRender, DropoutsAndValidBand) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  DepthRenderRequest req = level_at(1.0);
  req.scene.invalid_fraction = 0.1;
  DepthRenderStats st;
  (void)r.render(req, &st);
  const double n = 165.0 * 120.0;
  EXPECT_NEAR(st.invalid_pixels / n, 0.1, 4 * std::sqrt(0.1 * 0.9 / n));
  // Beyond max_range_m (4 m) every pixel is invalid.
  req = level_at(4.5);
  (void)r.render(req, &st);
  EXPECT_EQ(st.invalid_pixels, 165 * 120);
}

TEST(DepthRender, PaintBiasAndFixedPattern) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  DepthRenderRequest req = level_at(1.0);
  req.scene.marker = tof::test::h1();
  req.scene.paint_range_bias_m = 0.01;
  const auto painted = r.render(req);
  const auto bare = r.render(level_at(1.0));
  // The H's crossbar covers the deck centre; the ring passes 0.28 m out; between them, bare deck.
  const CameraModel& m = cam.model;
  const Pose D_T =
      (camera_pose_in_target(req.target_from_body, req.mount) * cam.main_from_depth).inverse();
  const auto at = [&](const std::vector<std::uint16_t>& f, const Vec3& p_T) {
    const Vec2 px = *m.project(D_T.apply(p_T));
    return f[static_cast<std::size_t>(std::lround(px.y()) * m.width() + std::lround(px.x()))] *
           cam.scale_m;
  };
  EXPECT_NEAR(at(painted, Vec3::Zero()) - at(bare, Vec3::Zero()), 0.01, 2e-4);
  EXPECT_NEAR(at(painted, Vec3(0.0, 0.28, 0.0)) - at(bare, Vec3(0.0, 0.28, 0.0)), 0.01, 2e-4);
  EXPECT_NEAR(at(painted, Vec3(0.2, 0.0, 0.0)) - at(bare, Vec3(0.2, 0.0, 0.0)), 0.0, 1e-12);
  // Fixed-pattern offsets: the same for every frame of a scene, σ as configured.
  req = level_at(1.0);
  req.scene.fixed_pattern_sigma_m = 0.003;
  req.seed = 1;
  const auto a = r.render(req);
  req.seed = 2;
  const auto b = r.render(req);
  EXPECT_EQ(a, b);  // no temporal noise in level_at: only the pattern
  double s2 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = (a[i] - bare[i]) * cam.scale_m;
    s2 += e * e;
  }
  EXPECT_NEAR(std::sqrt(s2 / static_cast<double>(a.size())), 0.003, 0.0002);
}

TEST(DepthRender, DeterministicPerSeed) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  DepthRenderRequest req;
  req.target_from_body = body_over_deck(0.05, -0.02, 1.2, 5, -8, 30);
  req.scene.invalid_fraction = 0.02;
  req.seed = 3;
  const auto a = r.render(req), b = r.render(req);
  EXPECT_EQ(a, b);
  req.seed = 4;
  EXPECT_NE(a, r.render(req));
}

TEST(DepthRender, RejectsBadRequests) {
  const DepthCamera cam = tof::test::pmd();
  const DepthRenderer r(cam);
  std::vector<std::uint16_t> small(10);
  EXPECT_THROW((void)r.render_into(level_at(1.0), small), std::invalid_argument);
  DepthRenderRequest req = level_at(1.0);
  req.scene.supersample = 0;
  EXPECT_THROW((void)r.render(req), std::invalid_argument);
  req = level_at(1.0);
  req.target_from_body.p.x() = std::nan("");
  EXPECT_THROW((void)r.render(req), std::invalid_argument);
}

}  // namespace
}  // namespace deckhand::render
