// The moiré estimator on renderer frames (src/render): the fixed-point stage against its double
// reference on every frame, no allocation per frame, both pixel formats, and each degradation
// of issue item 8 — the output must say what degraded and must never carry a wrong wrap
// silently.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/alloc_counter.h"
#include "tests/unit/moire/moire_scenes.h"

namespace deckhand::moire {
namespace {

using test::Scene;
using test::SceneClass;

struct Bench {
  CameraFile cam;
  TargetFile tf = test::mt1();
  const MoireTarget& mt = test::moire_of(tf);
  render::Renderer renderer;
  MoireEstimator est;
  std::vector<std::uint8_t> frame;

  explicit Bench(PixelFormat f = PixelFormat::kYuyv, MoireSettings s = {})
      : cam(test::cam_moire(f)),
        renderer(cam, tf),
        est(cam.model, cam.sensor, mt, CameraMount::spec_default(), s),
        frame(renderer.frame_bytes()) {}

  ImageView view() const {
    return make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
  }
  VisionMeasurement run(const render::RenderRequest& req, std::uint64_t n = 0, std::int64_t t = 0,
                        render::RenderStats* st = nullptr) {
    const render::RenderStats s = renderer.render_into(req, frame);
    if (st != nullptr) {
      *st = s;
    }
    return est.process(view(), n, t);
  }
};

// Unwrapped start phase the estimator reports for window w, and the truth's.
double reported_start_phase(const VisionMeasurement& m, int w) {
  return m.extra[static_cast<std::size_t>(kColPhaseFx + 2 * w)] +
         2 * kDetPi * m.extra[static_cast<std::size_t>(kColWrapFx + 2 * w)];
}

// No silent wrong wraps: every window's start phase within π of the truth.
void expect_wraps_right(const Bench& b, const VisionMeasurement& m, const Pose& truth,
                        const char* what) {
  for (int w = 0; w < kWindowCount; ++w) {
    const double err = reported_start_phase(m, w) - test::true_start_phase(b.est, w, b.mt, truth);
    EXPECT_LT(std::abs(err), kDetPi)
        << what << ": wrap error in " << kWindowNames[static_cast<std::size_t>(w)];
  }
}

void expect_close(const VisionMeasurement& m, const Pose& truth, double lateral_m, double tilt_deg,
                  const char* what) {
  ASSERT_TRUE(m.ok()) << what << " flags " << std::hex << m.flags << std::dec << " cross-check "
                      << m.extra[kColCrossCheck];
  const test::PoseError e = test::pose_error(m.target_from_body, truth);
  EXPECT_LT(std::hypot(e.e[0], e.e[1]), lateral_m) << what;
  EXPECT_LT(std::abs(e.e[2]), 3 * lateral_m) << what;
  EXPECT_LT(std::abs(e.e[3]), tilt_deg) << what << " roll";
  EXPECT_LT(std::abs(e.e[4]), tilt_deg) << what << " pitch";
  EXPECT_LT(std::abs(e.e[5]), 0.5) << what << " yaw";
}

TEST(MoireRender, FixedPointAgreesWithDoubleReferenceOnEveryFrame) {
  Bench b;
  std::mt19937_64 rng(21);
  SceneClass c;
  c.tilt_max_deg = 30;
  double worst = 0;
  int windows = 0;
  for (int i = 0; i < 16; ++i) {
    c.realistic = i % 2 == 0;
    const Scene s = test::random_scene(rng, c, b.cam.model, b.mt);
    b.est.reset();
    const VisionMeasurement m = b.run(s.request);
    ASSERT_TRUE(m.ok());
    const auto& d = b.est.detail();
    for (int w = 0; w < kWindowCount; ++w) {
      const auto k = static_cast<std::size_t>(w);
      if (!d.phases[k].valid) {
        continue;
      }
      auto ref_sums = std::make_unique<SegmentSumsF>();
      sample_window_double(b.view(), d.plans[k], b.est.settings().channel, b.cam.sensor.gamma,
                           b.est.settings().linearize_gamma, ref_sums.get());
      const double ref =
          reference_window_phase(d.plans[k], *ref_sums, d.phases[k], b.est.settings().phase.dc);
      ASSERT_TRUE(std::isfinite(ref));
      const double diff = std::abs(det_wrap_pi(d.phases[k].phase_rad - ref));
      EXPECT_LT(diff, 0.005) << "frame " << i << " window " << kWindowNames[k];
      worst = std::max(worst, diff);
      ++windows;
    }
  }
  EXPECT_GT(windows, 60);
  std::printf("fixed vs double on %d rendered windows: worst %.2e rad\n", windows, worst);
}

TEST(MoireRender, ProcessDoesNotAllocate) {
  ASSERT_TRUE(allocation_counter_active());
  Bench b;
  std::mt19937_64 rng(22);
  SceneClass c;
  const Scene s = test::random_scene(rng, c, b.cam.model, b.mt);
  b.renderer.render_into(s.request, b.frame);
  b.est.process(b.view(), 0, 0);  // first frame: full search
  AllocationScope scope;
  for (int i = 1; i < 6; ++i) {
    const VisionMeasurement m =
        b.est.process(b.view(), static_cast<std::uint64_t>(i), i * 33'000'000);
    EXPECT_TRUE(m.ok());
    EXPECT_NE(m.flags & kFlagTracking, 0u);
  }
  b.est.reset();
  b.est.process(b.view(), 9, 0);  // full search after a reset
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(MoireRender, Rgb24AndYuyvBothMeasure) {
  for (PixelFormat f : {PixelFormat::kYuyv, PixelFormat::kRgb24}) {
    for (SampleChannel ch : {SampleChannel::kLuma, SampleChannel::kBandSum}) {
      MoireSettings set;
      set.channel = ch;
      Bench b(f, set);
      std::mt19937_64 rng(23);
      SceneClass c;
      c.tilt_max_deg = 20;
      for (int i = 0; i < 3; ++i) {
        const Scene s = test::random_scene(rng, c, b.cam.model, b.mt);
        b.est.reset();
        const VisionMeasurement m = b.run(s.request);
        expect_close(m, s.truth, 0.002, 0.1, to_string(f).data());
        EXPECT_EQ(b.est.detail().source[0], AttitudeSource::kFine);
        EXPECT_EQ(b.est.detail().source[1], AttitudeSource::kFine);
      }
    }
  }
}

TEST(MoireRender, GreyCameraIsRefusedWithAReason) {
  const CameraFile cam = test::cam_moire(PixelFormat::kGrey);
  const TargetFile tf = test::mt1();
  try {
    MoireEstimator e(cam.model, cam.sensor, test::moire_of(tf), CameraMount::spec_default(), {});
    FAIL() << "GREY accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("GREY"), std::string::npos);
  }
}

Scene level_scene(double x, double y, double h, double yaw_deg, double roll = 3,
                  double pitch = -2) {
  Scene s;
  const CameraFile cam = test::cam_moire();
  const TargetFile tf = test::mt1();
  EXPECT_TRUE(test::lights_in_view(cam.model, test::moire_of(tf),
                                   test::pose_from(x, y, -h, roll, pitch, yaw_deg), 10.0))
      << "test scene with a light out of view";
  s.truth = test::pose_from(x, y, -h, roll, pitch, yaw_deg);
  s.request.target_from_body = s.truth;
  s.request.seed = 99;
  s.request.moire.lights = render::random_light_appearance(5, 1.2e-3, 0.3);
  return s;
}

std::array<Vec2, 4> quad(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

TEST(MoireRobustness, WholeFineWindowOccludedFallsBackToCoarse) {
  Bench b;
  Scene s = level_scene(0.01, -0.02, 0.55, 30);
  s.request.moire.occluders.push_back(quad(-0.11, -0.105, 0.11, -0.065));  // all of FX
  const VisionMeasurement m = b.run(s.request);
  expect_close(m, s.truth, 0.002, 0.1, "FX occluded");
  EXPECT_NE(m.flags & kFlagDegradedWindow, 0u);
  EXPECT_NE(m.flags & kMoireFlagCoarseAttitude, 0u);
  EXPECT_FALSE(b.est.detail().phases[kFx].valid);
  EXPECT_EQ(m.extra[kColAttXSource], static_cast<double>(AttitudeSource::kCoarse));
  EXPECT_EQ(m.extra[kColAttYSource], static_cast<double>(AttitudeSource::kFine));
  expect_wraps_right(b, m, s.truth, "FX occluded");
}

TEST(MoireRobustness, PartlyOccludedWindowDropsOnlyThoseSegments) {
  Bench b;
  Scene s = level_scene(-0.01, 0.01, 0.5, -80);
  s.request.moire.occluders.push_back(quad(0.065, -0.07, 0.105, -0.01));  // half of FY
  const VisionMeasurement m = b.run(s.request);
  expect_close(m, s.truth, 0.002, 0.1, "FY half occluded");
  const WindowPhase& fy = b.est.detail().phases[kFy];
  EXPECT_TRUE(fy.valid);
  EXPECT_TRUE(fy.occluded);
  EXPECT_LT(fy.segments_kept, fy.segments_inside);
  EXPECT_NE(m.flags & kMoireFlagOccluded, 0u);
  EXPECT_EQ(m.extra[kColAttYSource], static_cast<double>(AttitudeSource::kFine));
  expect_wraps_right(b, m, s.truth, "FY half occluded");
}

TEST(MoireRobustness, AllWindowsOccludedIsLightsOnlyAndSaysSo) {
  Bench b;
  Scene s = level_scene(0.0, 0.0, 0.6, 10);
  s.request.moire.occluders.push_back(quad(-0.106, -0.106, 0.106, 0.106));  // every window
  const VisionMeasurement m = b.run(s.request);
  ASSERT_TRUE(m.ok());
  EXPECT_NE(m.flags & kMoireFlagLightsAttitude, 0u);
  EXPECT_EQ(m.extra[kColAttXSource], static_cast<double>(AttitudeSource::kLights));
  EXPECT_EQ(m.extra[kColAttYSource], static_cast<double>(AttitudeSource::kLights));
}

TEST(MoireRobustness, SaturatedBacklightIsFlaggedAndStillRight) {
  Bench b;
  for (double gain : {1.6, 3.0}) {
    Scene s = level_scene(0.01, 0.0, 0.5, 100);
    s.request.moire.backlight_gain = gain;
    b.est.reset();
    const VisionMeasurement m = b.run(s.request);
    expect_close(m, s.truth, 0.002, 0.15, "saturated");
    EXPECT_NE(m.flags & kMoireFlagSaturated, 0u) << gain;
    expect_wraps_right(b, m, s.truth, "saturated");
  }
}

TEST(MoireRobustness, ExposureChanges) {
  Bench b;
  for (double gain : {0.35, 0.6, 1.4}) {
    Scene s = level_scene(-0.02, 0.01, 0.7, -150, 8, 5);
    s.request.exposure_gain = gain;
    b.est.reset();
    const VisionMeasurement m = b.run(s.request);
    expect_close(m, s.truth, 0.002, 0.1, "exposure");
    expect_wraps_right(b, m, s.truth, "exposure");
  }
}

TEST(MoireRobustness, OneLightLost) {
  Bench b;
  const Scene base = level_scene(0.01, 0.0, 0.5, 45);
  // Without history: a missing D or E leaves the A-B-C line, which still labels the rest.
  for (int lost : {3, 4}) {
    Scene s = base;
    s.request.moire.lights[static_cast<std::size_t>(lost)].brightness = 0.0;
    b.est.reset();
    const VisionMeasurement m = b.run(s.request);
    expect_close(m, s.truth, 0.003, 0.15, "light lost, no history");
    EXPECT_NE(m.flags & kFlagLightMissing, 0u);
    EXPECT_EQ(m.extra[kColLights], 4.0);
  }
  // Any light, with the previous frame's labels — inside their validity: 33 ms at a hover's
  // bounds (0.3 m/s, 30°/s) moves a light by < 30 px, half the A–B distance at 0.5 m.
  MoireSettings hover;
  hover.motion.max_speed_m_s = 0.3;
  hover.motion.max_angular_rate_rad_s = deg_to_rad(30.0);
  Bench t(PixelFormat::kYuyv, hover);
  for (int lost = 0; lost < 5; ++lost) {
    t.est.reset();
    ASSERT_TRUE(t.run(base.request, 0, 0).ok());
    Scene s = base;
    s.truth.p.x() += 0.004;
    s.request.target_from_body = s.truth;
    s.request.moire.lights[static_cast<std::size_t>(lost)].brightness = 0.0;
    const VisionMeasurement m = t.run(s.request, 1, 33'000'000);
    expect_close(m, s.truth, 0.003, 0.15, "light lost, tracked");
    EXPECT_NE(m.flags & kFlagLightMissing, 0u);
    expect_wraps_right(t, m, s.truth, "light lost");
    // The same frame 2 s later: the motion bound no longer keeps the labels (nor anything) valid.
    const VisionMeasurement late = t.run(s.request, 2, 2'033'000'000);
    if (lost <= 2) {
      EXPECT_FALSE(late.ok()) << "A, B or C missing and the history lapsed: must be lost";
    } else {
      expect_close(late, s.truth, 0.003, 0.15, "light lost, history lapsed");
    }
    EXPECT_NE(late.flags & kFlagHistoryDropped, 0u);
  }
  // B lost with no history: A, C, D, E cannot be labelled safely, so the frame is lost.
  Scene s = base;
  s.request.moire.lights[1].brightness = 0.0;
  b.est.reset();
  EXPECT_FALSE(b.run(s.request).ok());
}

TEST(MoireRobustness, TargetPartlyOutOfView) {
  Bench b;
  // Far off-centre: the lights are in, part of a window is out of the frame.
  Scene s = level_scene(0.0, 0.0, 0.34, 90, 0, 0);
  for (double dy : {0.05, -0.05}) {
    s.truth.p.y() = dy;
    s.request.target_from_body = s.truth;
    if (!test::lights_in_view(b.cam.model, b.mt, s.truth, 2.0)) {
      continue;
    }
    b.est.reset();
    const VisionMeasurement m = b.run(s.request);
    expect_close(m, s.truth, 0.002, 0.1, "partly out of view");
    EXPECT_NE(m.flags & kFlagPartialTarget, 0u);
    expect_wraps_right(b, m, s.truth, "partly out of view");
  }
}

TEST(MoireRobustness, LightsOnlyModeIsThePnpBaseline) {
  MoireSettings set;
  set.mode = MoireMode::kLightsOnly;
  Bench b(PixelFormat::kYuyv, set);
  Bench full;
  const Scene s = level_scene(0.01, -0.01, 0.6, 200, 6, -5);
  const VisionMeasurement m = b.run(s.request);
  const VisionMeasurement f = full.run(s.request);
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(f.ok());
  EXPECT_DOUBLE_EQ(m.target_from_body.p.x(), f.extra[kColPnpX]);
  EXPECT_DOUBLE_EQ(m.target_from_body.p.z(), f.extra[kColPnpZ]);
  EXPECT_TRUE(std::isnan(m.extra[kColPhaseFx]));  // no fringe stage in this mode
}

}  // namespace
}  // namespace deckhand::moire
