// DeckTracker: the per-frame measurement replay and dh-depth run — the region from a fresh
// marker pose, the centred window once it is stale, and a paint mask that follows the planes
// down after the H is lost.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/alloc_counter.h"
#include "render/depth_renderer.h"
#include "tests/unit/tof/tof_scenes.h"
#include "vision/tof/deck_tracker.h"

namespace deckhand::tof {
namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Rig {
  DepthCamera cam = test::pmd();
  HMarkerTarget h = test::h1();
  CameraMount mount = CameraMount::spec_default();
  render::DepthRenderer renderer{cam};

  std::vector<std::uint8_t> frame(const Pose& body, std::uint64_t seed, double paint_bias) const {
    render::DepthRenderRequest req;
    req.target_from_body = body;
    req.seed = seed;
    req.scene.marker = h;
    req.scene.paint_range_bias_m = paint_bias;
    const auto counts = renderer.render(req);
    std::vector<std::uint8_t> bytes(counts.size() * 2);
    for (std::size_t i = 0; i < counts.size(); ++i) {
      bytes[2 * i] = static_cast<std::uint8_t>(counts[i] & 0xff);
      bytes[2 * i + 1] = static_cast<std::uint8_t>(counts[i] >> 8);
    }
    return bytes;
  }
};

double tilt_error_deg(const DeckPlane& p, double roll_deg, double pitch_deg) {
  return std::max(std::fabs(rad_to_deg(p.roll_rad) - roll_deg),
                  std::fabs(rad_to_deg(p.pitch_rad) - pitch_deg));
}

TEST(DeckTracker, RegionFromAFreshMarkerPoseElseTheWindow) {
  Rig r;
  DeckTracker t(r.cam, r.mount, r.h);
  const Pose body = test::body_over_deck(0.05, -0.03, 1.2, 5.0, -4.0, 20.0);
  const auto f = r.frame(body, 1, 0.01);
  DeckMeasurement m = t.measure(f, 1000 * kMs);
  EXPECT_EQ(m.roi, RoiSource::kWindow);  // no marker pose yet
  EXPECT_FALSE(m.paint_masked);
  t.set_marker_pose(body, 1000 * kMs);
  m = t.measure(f, 1050 * kMs);
  EXPECT_EQ(m.roi, RoiSource::kMarker);
  EXPECT_TRUE(m.paint_masked);
  ASSERT_TRUE(m.plane.ok());
  EXPECT_LT(tilt_error_deg(m.plane, 5.0, -4.0), 0.5);
  EXPECT_NEAR(m.plane.height_m, 1.2, 0.01);
  EXPECT_EQ(m.t_ns, 1050 * kMs);
  m = t.measure(f, 1300 * kMs);  // 300 ms after the pose: stale
  EXPECT_EQ(m.roi, RoiSource::kWindow);
  EXPECT_TRUE(m.paint_masked);
  // Wrong size: reported, not thrown.
  const std::vector<std::uint8_t> shorter(f.begin(), f.end() - 2);
  EXPECT_EQ(t.measure(shorter, 1400 * kMs).plane.status, DeckPlaneStatus::kBadFrame);
  // No marker painted on the deck: the window, never a mask.
  DeckTracker bare(r.cam, r.mount, std::nullopt);
  bare.set_marker_pose(body, 1000 * kMs);
  m = bare.measure(f, 1000 * kMs);
  EXPECT_EQ(m.roi, RoiSource::kWindow);
  EXPECT_FALSE(m.paint_masked);
}

// The H lost at 0.6 m, the vehicle sinks to 0.15 m while rolling and pitching: the paint mask
// (the last H pose's x, y and yaw, each plane's height and tilt) and the robust weights keep the
// paint, 1 cm off the deck, out of the fit all the way down. Without the mask the robust weights
// and the integrity checks refuse most planes and keep the rest within the goal; with neither,
// the paint tilts the plane by degrees.
TEST(DeckTracker, PaintMaskFollowsThePlanesAfterTheMarkerIsLost) {
  Rig r;
  DeckTracker t(r.cam, r.mount, r.h);
  DeckTracker bare(r.cam, r.mount, std::nullopt);  // the same frames with the paint kept
  DeckTrackerSettings plain;  // ... and no robust weights nor integrity checks (issue 11's fit)
  plain.fit.coherent_passes = 0;
  plain.fit.max_sigma_scale = 1e9;
  plain.fit.max_coherent_fraction = 1.0;
  plain.fit.max_tilt_sigma_rad = 1.0;
  DeckTracker naive(r.cam, r.mount, std::nullopt, plain);
  const double x = 0.04, y = 0.02, yaw = 35.0;
  t.set_marker_pose(test::body_over_deck(x, y, 0.6, 0.0, 0.0, yaw), 0);
  double worst_tracked = 0.0, worst_bare = 0.0, worst_naive = 0.0;
  int ok = 0, ok_bare = 0;
  for (int k = 0; k < 10; ++k) {
    const double height = 0.6 - 0.05 * k;
    const double roll = 3.0 * std::sin(0.7 * k), pitch = -2.0 * std::cos(0.5 * k);
    const auto f = r.frame(test::body_over_deck(x, y, height, roll, pitch, yaw), 10 + k, 0.01);
    const DeckMeasurement m = t.measure(f, (250 + 50 * k) * kMs);
    EXPECT_EQ(m.roi, RoiSource::kWindow);
    const DeckMeasurement b = bare.measure(f, (250 + 50 * k) * kMs);
    if (b.plane.ok()) {
      ++ok_bare;
      worst_bare = std::max(worst_bare, tilt_error_deg(b.plane, roll, pitch));
    }
    const DeckMeasurement c = naive.measure(f, (250 + 50 * k) * kMs);
    if (c.plane.ok()) {
      worst_naive = std::max(worst_naive, tilt_error_deg(c.plane, roll, pitch));
    }
    if (!m.plane.ok()) {
      continue;
    }
    ++ok;
    EXPECT_NEAR(m.plane.height_m, height, 0.01) << height;
    worst_tracked = std::max(worst_tracked, tilt_error_deg(m.plane, roll, pitch));
  }
  EXPECT_GE(ok, 7);
  EXPECT_GE(ok_bare, 1);  // without the mask most planes are refused as inconsistent
  EXPECT_LT(worst_tracked, 1.0);
  EXPECT_LT(worst_bare, 1.0);
  std::printf(
      "worst tilt error: paint masked %.2f deg, paint kept %.2f deg, paint kept without "
      "robust weights %.2f deg\n",
      worst_tracked, worst_bare, worst_naive);
  EXPECT_GT(worst_naive, 2.0);  // what the mask and the robust weights keep out
}

TEST(DeckTracker, MeasureDoesNotAllocate) {
  Rig r;
  DeckTracker t(r.cam, r.mount, r.h);
  const Pose body = test::body_over_deck(0.0, 0.0, 0.9, 2.0, 1.0, 0.0);
  const auto f = r.frame(body, 3, 0.01);
  t.set_marker_pose(body, 0);
  (void)t.measure(f, 0);
  ASSERT_TRUE(allocation_counter_active());
  AllocationScope scope;
  for (int i = 0; i < 4; ++i) {
    t.set_marker_pose(body, i * 50 * kMs);
    EXPECT_TRUE(t.measure(f, i * 50 * kMs).plane.ok());
    EXPECT_TRUE(t.measure(f, i * 50 * kMs + 400 * kMs).plane.ok());  // the window
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace deckhand::tof
