// Renderer contract: sizes and formats, errors, determinism, no allocation per frame, truth.
#include <gtest/gtest.h>

#include <stdexcept>

#include "core/alloc_counter.h"
#include "render_test_support.h"

namespace deckhand::render {
namespace {

using test::fnv1a;
using test::level_pose;
using test::reference_camera;
using test::reference_target;

RenderRequest realistic_moire_request() {
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.02, -0.01, -0.45, 5, -4, 20);
  req.target_from_body_end = pose_from_xyz_rpy_deg(0.024, -0.008, -0.449, 5.2, -4.1, 20.3);
  req.moire.lights = random_light_appearance(4, 0.0015, 0.2);
  req.moire.occluders = {
      {Vec2(-0.05, -0.1), Vec2(-0.03, -0.1), Vec2(-0.03, -0.06), Vec2(-0.05, -0.06)}};
  req.seed = 77;
  return req;
}

RenderRequest busy_h_request() {
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.1, -0.05, -1.6, 4, -3, 35);
  req.h.occluders = {{Vec2(-0.1, 0.0), Vec2(0.05, 0.02), Vec2(0.0, 0.15)}};
  req.h.occluder_height_m = 0.2;
  req.h.clutter_count = 12;
  req.h.wear = 0.6;
  req.h.rain_streaks = 8;
  req.h.glare_strength = 0.4;
  req.h.glare_center_px = Vec2(600, 100);
  req.h.glare_radius_px = 90;
  req.h.illumination_gradient = 0.3;
  req.seed = 5;
  return req;
}

TEST(Renderer, FrameSizeFollowsTheCameraFormat) {
  const TargetFile mt1 = reference_target("mt1");
  for (PixelFormat f : {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kRgb24}) {
    CameraFile cam = reference_camera("cam-moire");
    cam.model.set_pixel_format(f);
    Renderer r(cam, mt1);
    EXPECT_EQ(r.frame_bytes(), frame_bytes(f, 640, 480));
    RenderRequest req;
    req.target_from_body = level_pose(0, 0, 0.5);
    EXPECT_EQ(r.render(req).size(), r.frame_bytes());
    std::vector<std::uint8_t> wrong(r.frame_bytes() - 1);
    EXPECT_THROW(r.render_into(req, wrong), std::invalid_argument);
  }
}

TEST(Renderer, RejectsBadRequestsWithAReason) {
  Renderer r(reference_camera("cam-pelican"), reference_target("h1"));
  RenderRequest req;
  req.target_from_body = level_pose(0, 0, 1.5);
  req.supersample = 0;
  try {
    r.render(req);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("supersample"), std::string::npos);
  }
  req.supersample = 2;
  req.h.occluders = {{Vec2(0, 0), Vec2(1, 0)}};
  EXPECT_THROW(r.render(req), std::invalid_argument);
}

TEST(Renderer, DeterministicForASeed) {
  Renderer r(reference_camera("cam-moire"), reference_target("mt1"));
  RenderRequest req = realistic_moire_request();
  const auto a = r.render(req);
  const auto b = r.render(req);
  EXPECT_EQ(a, b);
  req.seed = 78;
  const auto c = r.render(req);
  EXPECT_NE(a, c);
  // Without noise the seed does not matter; a second renderer gives the same bytes.
  req.noise = false;
  const auto d = r.render(req);
  req.seed = 79;
  Renderer r2(reference_camera("cam-moire"), reference_target("mt1"));
  EXPECT_EQ(d, r2.render(req));
}

// The same request must give the same bytes on every architecture (x86-64, i686, armhf and
// aarch64 all run this test). The hashes were recorded on x86-64; a renderer change that moves
// them on purpose updates them here, a change that moves them on one architecture only is a bug.
TEST(Renderer, GoldenFramesAreTheSameOnEveryArchitecture) {
  Renderer moire(reference_camera("cam-moire"), reference_target("mt1"));
  RenderStats st;
  const auto m = moire.render(realistic_moire_request(), &st);
  EXPECT_GT(st.time_samples, 1);
  Renderer h(reference_camera("cam-pelican"), reference_target("h1"));
  const auto hf = h.render(busy_h_request(), &st);
  RecordProperty("moire_hash", std::to_string(fnv1a(m)));
  RecordProperty("h_hash", std::to_string(fnv1a(hf)));
  EXPECT_EQ(fnv1a(m), 15403359936833638164ull) << "moire frame hash";
  EXPECT_EQ(fnv1a(hf), 2772801428008872476ull) << "H frame hash";
}

TEST(Renderer, NoAllocationPerFrame) {
  ASSERT_TRUE(allocation_counter_active());
  {
    Renderer r(reference_camera("cam-moire"), reference_target("mt1"));
    std::vector<std::uint8_t> out(r.frame_bytes());
    RenderRequest req = realistic_moire_request();
    r.render_into(req, out);  // warm-up: caches for this request
    req.seed = 3;
    req.target_from_body = pose_from_xyz_rpy_deg(0.0, 0.01, -0.5, -3, 2, 10);
    req.target_from_body_end = pose_from_xyz_rpy_deg(0.005, 0.01, -0.5, -3, 2, 10.5);
    AllocationScope scope;
    r.render_into(req, out);
    EXPECT_EQ(scope.allocations(), 0u);
  }
  {
    Renderer r(reference_camera("cam-pelican"), reference_target("h1"));
    std::vector<std::uint8_t> out(r.frame_bytes());
    RenderRequest req = busy_h_request();
    r.render_into(req, out);
    req.seed = 6;
    req.target_from_body = pose_from_xyz_rpy_deg(-0.1, 0.05, -1.2, 0, 5, 100);
    AllocationScope scope;
    r.render_into(req, out);
    EXPECT_EQ(scope.allocations(), 0u);
  }
}

TEST(Renderer, TruthIsTheProjectionOfTheTarget) {
  const CameraFile cam = reference_camera("cam-moire");
  const TargetFile tgt = reference_target("mt1");
  Renderer r(cam, tgt);
  RenderRequest req;
  req.target_from_body = pose_from_xyz_rpy_deg(0.03, -0.02, -0.6, 10, -5, 40);
  req.moire.lights[2].hotspot_offset_m = Vec2(0.001, -0.0005);
  RenderStats st;
  r.render(req, &st);
  // Independently: Eigen pose algebra and CameraModel::project.
  const Pose T_TC = camera_pose_in_target(req.target_from_body, req.mount);
  const auto& m = std::get<MoireTarget>(tgt.target);
  for (int i = 0; i < 5; ++i) {
    const Vec2 c = m.lights[i].position_m;
    const auto px = cam.model.project(T_TC.R.transpose() * (Vec3(c.x(), c.y(), 0) - T_TC.p));
    ASSERT_TRUE(px);
    EXPECT_NEAR((st.light_px[i] - *px).norm(), 0.0, 1e-9);
    EXPECT_TRUE(st.light_in_view[i]);
  }
  EXPECT_GT((st.light_centroid_px[2] - st.light_px[2]).norm(), 0.5);
  EXPECT_NEAR((st.light_centroid_px[0] - st.light_px[0]).norm(), 0.0, 1e-12);
}

TEST(Renderer, OccludedFractionOfTheH) {
  Renderer r(reference_camera("cam-pelican"), reference_target("h1"));
  RenderRequest req;
  req.target_from_body = level_pose(0, 0, 2.0);
  RenderStats st;
  r.render(req, &st);
  EXPECT_EQ(st.h_occluded_fraction, 0.0);
  // On the deck, x in [0, 0.2], y in [0.04, 0.1]: half of the +y upright (0.15 × 0.04) and a
  // corner of the crossbar (0.02 × 0.01), of the H's 0.3·0.04·2 + 0.04·0.10.
  const double area_h = 2 * 0.30 * 0.04 + 0.04 * 0.10;
  req.h.occluders = {{Vec2(0.0, 0.04), Vec2(0.2, 0.04), Vec2(0.2, 0.1), Vec2(0.0, 0.1)}};
  r.render(req, &st);
  EXPECT_NEAR(st.h_occluded_fraction, (0.15 * 0.04 + 0.02 * 0.01) / area_h, 1e-12);
  // Overlapping occluders count their union once: x in [-0.1, 0.05], y in [0.06, 0.2] adds
  // only the part of the upright the first one leaves, x in [-0.1, 0] × y in [0.06, 0.09].
  req.h.occluders.push_back({Vec2(-0.1, 0.06), Vec2(0.05, 0.06), Vec2(0.05, 0.2), Vec2(-0.1, 0.2)});
  r.render(req, &st);
  EXPECT_NEAR(st.h_occluded_fraction, (0.15 * 0.04 + 0.02 * 0.01 + 0.1 * 0.03) / area_h, 1e-12);
  // Raised by 0.5 m under a camera at 2 m straight above the centre, the shadow grows by
  // 2 / 1.5 about the nadir: a square of side 0.09 → 0.12 centred on the crossbar's centre.
  req.h.occluders = {
      {Vec2(-0.045, -0.045), Vec2(0.045, -0.045), Vec2(0.045, 0.045), Vec2(-0.045, 0.045)}};
  req.h.occluder_height_m = 0.5;
  r.render(req, &st);
  // 0.12 × 0.12 shadow: the crossbar (0.04 × 0.10) fully, plus the uprights' strips of
  // |y| in [0.05, 0.06], |x| <= 0.06 → 2 × 0.12 × 0.01.
  EXPECT_NEAR(st.h_occluded_fraction, (0.04 * 0.10 + 2 * 0.12 * 0.01) / area_h, 1e-12);
}

}  // namespace
}  // namespace deckhand::render
