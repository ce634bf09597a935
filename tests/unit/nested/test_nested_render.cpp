// Nested targets on renders (issue 20): the renderer draws the inner marker and nothing else
// differs from the reference target; the outer estimator reads the nested target exactly as it
// reads the reference one (MT-1N: the same bits; H-1N: the same accuracy) and the inner one is
// not disturbed by the outer's features; the nested estimator allocates nothing per frame, in
// any path. (The nested frames' golden hashes: test_nested_golden.cpp; the reference targets'
// digests: nested_cli.cmake.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/alloc_counter.h"
#include "tests/unit/nested/band_stats.h"

namespace deckhand::nested::test {
namespace {

// Pixels of two frames that differ, and the largest distance (px) of such a pixel from `c`.
struct Diff {
  int count = 0;
  double reach_px = 0;
};
Diff diff(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, int width,
          int bytes_per_px, const Vec2& c) {
  Diff d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) {
      const int px = static_cast<int>(i / static_cast<std::size_t>(bytes_per_px));
      const int row = px / width, col = px % width;
      const double dx = col - c.x(), dy = row - c.y();
      d.reach_px = std::max(d.reach_px, std::hypot(dx, dy));
      ++d.count;
    }
  }
  return d;
}

Vec2 centre_px(const CameraModel& cam, const Pose& T_B) {
  const Pose T_C = T_B * CameraMount::spec_default().body_from_camera;
  return *cam.project(T_C.R.transpose() * (Vec3::Zero() - T_C.p));
}

TEST(NestedRender, InnerMarkerDrawnWhereItIsAndNowhereElse) {
  for (Family f : {Family::kMoire, Family::kH}) {
    const CameraFile cam = camera_of(f);
    render::Renderer nested(cam, nested_target(f));
    render::Renderer ref(cam, reference_target(f));
    render::RenderRequest req;
    const double h = f == Family::kMoire ? 0.3 : 0.5;
    req.target_from_body = pose_of(0.004, -0.003, -h, 2, -1, 30);
    req.noise = false;
    const auto a = nested.render(req);
    const auto b = ref.render(req);
    const int bpp = cam.model.pixel_format() == PixelFormat::kGrey ? 1 : 2;
    const Diff d = diff(a, b, cam.model.width(), bpp, centre_px(cam.model, req.target_from_body));
    // The inner cell's square (half-diagonal 85 mm) and the inner H (half-diagonal 14 mm), seen
    // from h, plus the PSF's reach.
    const double reach_m = f == Family::kMoire ? 0.0849 : 0.014;
    const double limit = reach_m * cam.model.intrinsics().fx / h + 6;
    EXPECT_GT(d.count, f == Family::kMoire ? 2000 : 500);
    EXPECT_LT(d.reach_px, limit) << (f == Family::kMoire ? "MT-1N" : "H-1N");
    std::printf("%s: %d bytes differ, all within %.0f px of the centre (limit %.0f)\n",
                f == Family::kMoire ? "MT-1N" : "H-1N", d.count, d.reach_px, limit);
  }
}

TEST(NestedRender, InnerLightsAreBlueAndMt1sStayRed) {
  const CameraFile cam = camera_of(Family::kMoire);
  const TargetFile tf = nested_target(Family::kMoire);
  render::Renderer r(cam, tf);
  render::RenderRequest req;
  req.target_from_body = pose_of(0, 0, -0.45, 0, 0, 0);
  req.noise = false;
  const auto f = r.render(req);
  const Pose T_C = req.target_from_body * CameraMount::spec_default().body_from_camera;
  auto chroma_at = [&](const Vec2& p_T, int byte) {
    const auto px = cam.model.project(T_C.R.transpose() * (Vec3(p_T.x(), p_T.y(), 0) - T_C.p));
    const int x = static_cast<int>(std::lround(px->x())),
              y = static_cast<int>(std::lround(px->y()));
    return static_cast<int>(
               f[static_cast<std::size_t>(y * cam.model.width() * 2 + (x & ~1) * 2 + byte)]) -
           128;
  };
  for (const auto& l : std::get<MoireTarget>(tf.inner->target).lights) {
    EXPECT_GT(chroma_at(l.position_m, 1), 30) << "inner light " << l.id << ": U";
    EXPECT_LT(chroma_at(l.position_m, 3), 0) << "inner light " << l.id << ": V";
  }
  for (const auto& l : std::get<MoireTarget>(tf.target).lights) {
    EXPECT_GT(chroma_at(l.position_m, 3), 30) << "MT-1 light " << l.id << ": V";
    EXPECT_LT(chroma_at(l.position_m, 1), 0) << "MT-1 light " << l.id << ": U";
  }
}

// MT-1's estimator reads only red lights and its own windows, so on MT-1N it gives the same
// bits as on MT-1; the inner cell's estimator likewise reads only blue lights and its own
// windows, so MT-1's board around it changes nothing either (against the inner cell drawn
// alone on the floor).
TEST(NestedRender, MoireMarkersIgnoreEachOther) {
  const TargetFile tf = nested_target(Family::kMoire);
  Rig outer_on_nested(Family::kMoire, Mode::kOuterOnly, tf);
  Rig reference(Family::kMoire, Mode::kNested, reference_target(Family::kMoire));
  Rig inner_on_nested(Family::kMoire, Mode::kInnerOnly, tf);
  TargetFile alone = tf;
  alone.target = tf.inner->target;
  alone.inner.reset();
  Rig inner_alone(Family::kMoire, Mode::kNested, alone);
  std::mt19937_64 rng(11);
  int outer_ok = 0, inner_ok = 0;
  for (int i = 0; i < 12; ++i) {
    const double h = i < 6 ? 0.32 + 0.1 * i : 0.1 + 0.05 * (i - 6);
    Scene s = landing_scene(rng, h, SceneOptions{});
    // No motion blur: its time samples follow the drawn target's key points, which differ
    // between the nested target and the inner cell drawn alone.
    s.request.target_from_body_end.reset();
    // Uniform lights: the request's hotspots apply to the drawn target's own five lights (the
    // inner cell's when it is drawn alone, MT-1's when nested).
    s.request.moire.lights = {};
    const std::int64_t t = 1'000'000'000LL * i;
    const VisionMeasurement a = outer_on_nested.run(s.request, i, t);
    const VisionMeasurement b = reference.run(s.request, i, t);
    ASSERT_EQ(a.ok(), b.ok()) << h;
    if (a.ok()) {
      ++outer_ok;
      EXPECT_EQ(a.target_from_body.p, b.target_from_body.p) << h;
      EXPECT_EQ(a.target_from_body.R, b.target_from_body.R) << h;
      EXPECT_EQ(a.flags, b.flags) << h;
    }
    const VisionMeasurement c = inner_on_nested.run(s.request, i, t);
    const VisionMeasurement d = inner_alone.run(s.request, i, t);
    ASSERT_EQ(c.ok(), d.ok()) << h;
    if (c.ok()) {
      ++inner_ok;
      EXPECT_EQ(c.target_from_body.p, d.target_from_body.p) << h;
      EXPECT_EQ(c.target_from_body.R, d.target_from_body.R) << h;
    }
  }
  EXPECT_GE(outer_ok, 4);  // 0.32 m at some yaws is out of its reach
  EXPECT_GE(inner_ok, 8);  // 0.72 and 0.82 m are beyond its own
}

// The nested estimator allocates nothing per frame after start-up, in every path: the outer,
// the inner, both on one frame (a handover), and nothing found.
TEST(NestedRender, NoAllocationPerFrameInAnyPath) {
  ASSERT_TRUE(allocation_counter_active());
  for (Family f : {Family::kMoire, Family::kH}) {
    Rig rig(f, Mode::kNested, nested_target(f));
    std::mt19937_64 rng(3);
    const std::vector<double> heights = f == Family::kMoire
                                            ? std::vector<double>{0.5, 0.3, 0.25, 0.15, 0.1}
                                            : std::vector<double>{0.9, 0.5, 0.4, 0.2, 0.1};
    std::vector<std::vector<std::uint8_t>> frames;
    for (double h : heights) {
      const Scene s = landing_scene(rng, h, SceneOptions{});
      rig.renderer.render_into(s.request, rig.frame);
      frames.push_back(rig.frame);
    }
    frames.emplace_back(rig.frame.size(), 0);  // nothing in view
    auto run_all = [&](std::int64_t t0) {
      std::uint64_t n = 0;
      for (const auto& fr : frames) {
        const ImageView v = make_view(fr, rig.cam.model.pixel_format(), rig.cam.model.width(),
                                      rig.cam.model.height());
        rig.est->process(v, n, t0 + static_cast<std::int64_t>(n) * 33'333'333);
        ++n;
      }
    };
    run_all(0);  // warm-up: every path once
    auto* nested = dynamic_cast<NestedEstimator*>(rig.est.get());
    ASSERT_NE(nested, nullptr);
    const std::uint64_t second = nested->stats().second_runs;
    AllocationScope scope;
    run_all(1'000'000'000);
    EXPECT_EQ(scope.allocations(), 0u) << (f == Family::kMoire ? "MT-1N" : "H-1N");
    EXPECT_GT(nested->stats().second_runs, second);  // the two-run path was taken
    EXPECT_GT(nested->stats().inner, 0u);
    EXPECT_GT(nested->stats().outer, 0u);
  }
}

}  // namespace
}  // namespace deckhand::nested::test
