// Issue 19 on the project renderer: the scale-free contour stage, the fitted proportions and the
// ring that is measured or dropped — a target file off by up to 10 %, an H filling the frame
// with its ring cut by the frame edge, dark-on-light paint, no allocation after the first frame.
// (Photo-like renders by an independent renderer: mat_photos_test.py.)
#include <gtest/gtest.h>

#include <cmath>

#include "core/alloc_counter.h"
#include "render/renderer.h"
#include "scenarios.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_detector.h"

namespace deckhand::hmarker {
namespace {

const std::string kSrcDir = DECKHAND_SOURCE_DIR;

test::Scenes& photo_scenes() {
  static test::Scenes s(kSrcDir);
  return s;
}

// The image of the H's centre for a render request.
Vec2 truth_centre(const test::Scenes& s, const render::RenderRequest& r) {
  const Pose C_T = (r.target_from_body * r.mount.body_from_camera).inverse();
  return s.camera.model.project(C_T.p).value_or(Vec2(-1e9, -1e9));
}

HMarkerTarget scaled(const HMarkerTarget& t, double w, double s, double c, double ring) {
  HMarkerTarget o = t;
  o.width_m *= w;
  o.stroke_m *= s;
  o.crossbar_height_m *= c;
  o.ring_outer_radius_m *= ring;
  return o;
}

struct Outcome {
  int frames = 0, found = 0, fitted = 0, dropped = 0, misplaced = 0;  // fitted: measured
  double err_w = 0, err_s = 0, err_c = 0;  // mean fitted/file − 1 over the measured frames
};

Outcome run(const HMarkerTarget& file, const std::vector<test::Frame>& frames) {
  test::Scenes& s = photo_scenes();
  HMarkerDetector det(s.camera.model, HModel::from_target(file), DetectorParams{});
  Outcome o;
  for (const test::Frame& f : frames) {
    const std::vector<std::uint8_t> px = s.render(f);
    const Detection& d = det.detect(
        make_view(px, PixelFormat::kGrey, s.camera.model.width(), s.camera.model.height()), {});
    ++o.frames;
    if (!d.found) {
      continue;
    }
    ++o.found;
    const Vec2 c = s.camera.model.project(d.pose.t_CT).value_or(Vec2(-1e9, -1e9));
    if ((c - truth_centre(s, f.request)).norm() > 3.0) {
      ++o.misplaced;
    }
    o.dropped += d.ring_dropped;
    // Measured (reported), whether or not the pose needed the fitted model.
    if (d.proportion_error[0] != 0 || d.proportion_error[1] != 0 || d.proportion_error[2] != 0) {
      ++o.fitted;
      o.err_w += d.proportion_error[0];
      o.err_s += d.proportion_error[1];
      o.err_c += d.proportion_error[2];
    }
  }
  if (o.fitted > 0) {
    o.err_w /= o.fitted;
    o.err_s /= o.fitted;
    o.err_c /= o.fitted;
  }
  return o;
}

std::vector<test::Frame> clean_frames(int n, std::uint64_t seed) {
  test::Scenes& s = photo_scenes();
  return test::make_sequence(test::Condition::kClean, n, seed, s.target, s.camera.model);
}

TEST(PhotoTolerance, TargetFileOffByTenPercentStillDetectsAndReportsTheError) {
  // The file says width ×1.1, stroke ×0.9, crossbar ×1.1, ring radius ×0.95 of the truth.
  const HMarkerTarget& truth = photo_scenes().target;
  const Outcome o = run(scaled(truth, 1.1, 0.9, 1.1, 0.95), clean_frames(24, 91));
  EXPECT_GE(o.found, 23) << "of " << o.frames;
  EXPECT_EQ(o.misplaced, 0);
  EXPECT_GE(o.fitted, o.found * 3 / 4) << "the proportions are measured where the file is off";
  // fitted / file − 1: 1/1.1 − 1 = −9.1 %, 1/0.9 − 1 = +11.1 %.
  EXPECT_NEAR(o.err_w, 1 / 1.1 - 1, 0.03);
  EXPECT_NEAR(o.err_s, 1 / 0.9 - 1, 0.04);
  EXPECT_NEAR(o.err_c, 1 / 1.1 - 1, 0.04);
}

TEST(PhotoTolerance, ExactFileKeepsItsProportions) {
  const Outcome o = run(photo_scenes().target, clean_frames(16, 92));
  EXPECT_EQ(o.found, o.frames);
  EXPECT_LE(o.fitted, 2) << "an exact file must not be remeasured from noise";
  EXPECT_EQ(o.dropped, 0) << "the ring fits: kept";
  EXPECT_EQ(o.misplaced, 0);
}

TEST(PhotoTolerance, AWrongRingIsDroppedNotFatal) {
  // A ring 30 % larger than the real one, and a file describing a ring the deck does not have.
  HMarkerTarget file = photo_scenes().target;
  file.ring_outer_radius_m *= 1.3;
  std::vector<test::Frame> frames = clean_frames(8, 93);
  const Outcome a = run(file, frames);
  EXPECT_EQ(a.found, a.frames);
  for (test::Frame& f : frames) {
    f.request.h.draw_ring = false;
  }
  const Outcome b = run(photo_scenes().target, frames);
  EXPECT_EQ(b.found, b.frames);
  EXPECT_EQ(b.dropped, b.found) << "no ring in the image: every detection says it was dropped";
}

// Frame-filling H's (330–400 px of a 480 px frame), seen straight down from 0.75–0.89 m at any
// yaw through cam-pelican's strong barrel lens: the ring (0.6 m across) is cut by the frame edge.
TEST(PhotoScale, HFillingTheFrameIsFoundWithItsRingCut) {
  test::Scenes& s = photo_scenes();
  std::vector<test::Frame> frames;
  for (int i = 0; i < 8; ++i) {
    test::Frame f;
    f.request.target_from_body.R = rotation_from_euler(
        {deg_to_rad(3.0 * std::sin(i)), deg_to_rad(2.0 * std::cos(i)), deg_to_rad(-170 + 45 * i)});
    const double h = 0.75 + 0.02 * i;
    // The camera's optical axis through the H's centre (cam-pelican's principal point is off
    // centre: the body sits where the H lands in the middle of the frame).
    f.request.target_from_body.p = f.request.target_from_body.R * Vec3(0.03, -0.02, -h);
    f.request.seed = 700 + static_cast<std::uint64_t>(i);
    f.request.scene_seed = 7;
    f.request.h.clutter_count = 4;
    frames.push_back(f);
  }
  HMarkerDetector det(s.camera.model, HModel::from_target(s.target), DetectorParams{});
  int found = 0;
  for (const test::Frame& f : frames) {
    const std::vector<std::uint8_t> px = s.render(f);
    const Detection& d = det.detect(
        make_view(px, PixelFormat::kGrey, s.camera.model.width(), s.camera.model.height()), {});
    const double h_px = s.camera.model.intrinsics().fx * s.target.length_m /
                        std::abs(f.request.target_from_body.p.z());
    SCOPED_TRACE("H " + std::to_string(h_px) + " px");
    EXPECT_TRUE(d.found) << to_string(d.reject);
    if (d.found) {
      ++found;
      EXPECT_LT(
          (s.camera.model.project(d.pose.t_CT).value_or(Vec2::Zero()) - truth_centre(s, f.request))
              .norm(),
          3.0);
    }
  }
  EXPECT_EQ(found, 8);
}

TEST(PhotoScale, DarkOnLightPaint) {
  test::Scenes& s = photo_scenes();
  HMarkerTarget file = s.target;
  file.polarity = MarkerPolarity::kDarkOnLight;
  std::vector<test::Frame> frames = clean_frames(8, 94);
  for (test::Frame& f : frames) {
    f.request.h.paint_dn = 35;
    f.request.h.deck_dn = 210;
  }
  const Outcome o = run(file, frames);
  EXPECT_EQ(o.found, o.frames);
  EXPECT_EQ(o.misplaced, 0);
}

TEST(PhotoScale, NoAllocationAfterTheFirstFrame) {
  test::Scenes& s = photo_scenes();
  HMarkerTarget file = scaled(s.target, 1.06, 0.95, 1.05, 1.03);
  HMarkerDetector det(s.camera.model, HModel::from_target(file), DetectorParams{});
  const std::vector<test::Frame> frames = clean_frames(3, 95);
  std::vector<std::vector<std::uint8_t>> px;
  for (const test::Frame& f : frames) {
    px.push_back(s.render(f));
  }
  std::vector<std::uint8_t> blank(px[0].size(), 60);
  const int w = s.camera.model.width(), h = s.camera.model.height();
  det.detect(make_view(px[0], PixelFormat::kGrey, w, h), {});
  AllocationScope scope;
  int found = 0;
  for (const auto& p : px) {
    found += det.detect(make_view(p, PixelFormat::kGrey, w, h), {}).found;
  }
  det.detect(make_view(blank, PixelFormat::kGrey, w, h), {});
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(found, 3);
}

}  // namespace
}  // namespace deckhand::hmarker
