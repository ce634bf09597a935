// Slow moiré tests on renderer frames: accuracy bounds against ground truth and against the
// lights-only PnP baseline, and the unwrapping goals of issue 4 — zero wrap errors on a
// continuous sequence with lateral speed peaks of 0.6 m/s at 30 fps, and on single frames with
// no history across the envelope. The full Table 1 is bench/moire/moire_accuracy.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "tests/unit/moire/moire_scenes.h"

namespace deckhand::moire {
namespace {

struct Rig {
  CameraFile cam = test::cam_moire();
  TargetFile tf = test::mt1();
  const MoireTarget& mt = test::moire_of(tf);
  render::Renderer renderer{cam, tf};
  MoireEstimator est{cam.model, cam.sensor, mt, CameraMount::spec_default(), MoireSettings{}};
  std::vector<std::uint8_t> frame = std::vector<std::uint8_t>(renderer.frame_bytes());
  VisionMeasurement run(const render::RenderRequest& r, std::uint64_t n, std::int64_t t) {
    renderer.render_into(r, frame);
    return est.process(
        make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height()), n, t);
  }
};

double start_phase_error(const Rig& rig, const VisionMeasurement& m, int w, const Pose& truth) {
  const double got = m.extra[static_cast<std::size_t>(kColPhaseFx + 2 * w)] +
                     2 * kDetPi * m.extra[static_cast<std::size_t>(kColWrapFx + 2 * w)];
  return got - test::true_start_phase(rig.est, w, rig.mt, truth);
}

// A wrap error in the paper's eq. 10 unwrapping: its fine n differs from the n the true pose
// gives the same wrapped phase.
bool eq10_wrap_error(const Rig& rig, const Pose& truth, int axis) {
  const auto& d = rig.est.detail();
  const auto a = static_cast<std::size_t>(axis);
  if (!d.paper_valid[a]) {
    return true;
  }
  const double truth_phase = test::true_start_phase(rig.est, axis == 0 ? kFx : kFy, rig.mt, truth);
  return d.paper_fine_wrap[a] != nearest_wrap(truth_phase, d.paper_fine_phase[a]);
}

TEST(MoireAccuracy, BoundsAndTwiceBetterThanLightsOnlyPnp) {
  Rig rig;
  std::mt19937_64 rng(31);
  for (double tilt : {5.0, 30.0}) {
    test::SceneClass c;
    c.tilt_max_deg = tilt;
    double ss[2][6] = {};
    int n = 0;
    for (int i = 0; i < 24; ++i) {
      const test::Scene s = test::random_scene(rng, c, rig.cam.model, rig.mt);
      rig.est.reset();
      const VisionMeasurement m = rig.run(s.request, 0, 0);
      ASSERT_TRUE(m.ok()) << "frame " << i;
      Pose pnp;
      pnp.p = Vec3(m.extra[kColPnpX], m.extra[kColPnpY], m.extra[kColPnpZ]);
      pnp.R =
          rotation_from_euler({deg_to_rad(m.extra[kColPnpRoll]), deg_to_rad(m.extra[kColPnpPitch]),
                               deg_to_rad(m.extra[kColPnpYaw])});
      const test::PoseError e0 = test::pose_error(m.target_from_body, s.truth);
      const test::PoseError e1 = test::pose_error(pnp, s.truth);
      for (int a = 0; a < 6; ++a) {
        ss[0][a] += e0.e[a] * e0.e[a];
        ss[1][a] += e1.e[a] * e1.e[a];
      }
      ++n;
    }
    auto rms = [&](int k, int a) { return std::sqrt(ss[k][a] / n); };
    const double lat0 = std::hypot(rms(0, 0), rms(0, 1)), lat1 = std::hypot(rms(1, 0), rms(1, 1));
    const double tilt0 = std::hypot(rms(0, 3), rms(0, 4)), tilt1 = std::hypot(rms(1, 3), rms(1, 4));
    std::printf(
        "±%g°: lateral RMSE moire %.2f mm, PnP %.2f mm; roll/pitch moire %.3f°, PnP %.3f°; "
        "z %.2f mm, yaw %.3f°\n",
        tilt, lat0 * 1e3, lat1 * 1e3, tilt0 / std::sqrt(2), tilt1 / std::sqrt(2), rms(0, 2) * 1e3,
        rms(0, 5));
    // Issue goals: 2× better than PnP; every cell under a quarter of the paper's best value
    // (X 0.58 cm², Y 0.34 cm², Z 2.19 cm², roll 0.27 deg², pitch 0.57 deg², yaw 0.94 deg²).
    EXPECT_LT(2 * lat0, lat1);
    EXPECT_LT(2 * tilt0, tilt1);
    EXPECT_LT(rms(0, 0) * 100 * rms(0, 0) * 100, 0.58 / 4);
    EXPECT_LT(rms(0, 1) * 100 * rms(0, 1) * 100, 0.34 / 4);
    EXPECT_LT(rms(0, 2) * 100 * rms(0, 2) * 100, 2.19 / 4);
    EXPECT_LT(rms(0, 3) * rms(0, 3), 0.27 / 4);
    EXPECT_LT(rms(0, 4) * rms(0, 4), 0.57 / 4);
    EXPECT_LT(rms(0, 5) * rms(0, 5), 0.94 / 4);
    // And the figures measured here, with margin (docs/accuracy.md).
    EXPECT_LT(lat0, 1.5e-3);
    EXPECT_LT(tilt0 / std::sqrt(2), 0.06);
  }
}

// Lateral speed peaks of 0.6 m/s at 30 fps, with attitude and yaw moving too, realistic renders
// with the motion blur of that speed. Zero wrap errors in the estimator's output and in the
// paper's own eq. 10 unwrapping.
void run_sequence(Rig& rig, double h0, double h1, double ax, double ay, double tilt_deg,
                  int frames) {
  rig.est.reset();
  int wraps = 0, eq10_wraps = 0, lost = 0;
  double peak = 0, max_lat = 0;
  const double dt = 1.0 / 30.0;
  auto pose_at = [&](double t) {
    const double h = h0 + (h1 - h0) * t / (frames * dt);
    return test::pose_from(ax * std::sin(12.0 * t), ay * std::sin(6.0 * t + 0.5), -h,
                           tilt_deg * std::sin(3.0 * t), -tilt_deg * std::sin(2.3 * t + 1.0),
                           90.0 + 6.0 * std::sin(1.5 * t));
  };
  for (int i = 0; i < frames; ++i) {
    const double t = i * dt;
    const Pose truth = pose_at(t);
    ASSERT_TRUE(test::lights_in_view(rig.cam.model, rig.mt, truth, 4.0))
        << "sequence leaves view at " << i;
    const Pose ahead = pose_at(t + 0.004);  // end of the 8 ms exposure
    peak = std::max(peak, (ahead.p - truth.p).head<2>().norm() / 0.004);
    render::RenderRequest req;
    req.target_from_body = truth;
    req.target_from_body_end = ahead;
    req.seed = 1000 + static_cast<std::uint64_t>(i);
    req.moire.lights = render::random_light_appearance(77, 1.2e-3, 0.3);
    const VisionMeasurement m = rig.run(req, static_cast<std::uint64_t>(i), std::llround(t * 1e9));
    if (!m.ok()) {
      ++lost;
      continue;
    }
    for (int w = 0; w < kWindowCount; ++w) {
      wraps += std::abs(start_phase_error(rig, m, w, truth)) < kDetPi ? 0 : 1;
    }
    eq10_wraps += eq10_wrap_error(rig, truth, 0) ? 1 : 0;
    eq10_wraps += eq10_wrap_error(rig, truth, 1) ? 1 : 0;
    const test::PoseError e = test::pose_error(m.target_from_body, truth);
    max_lat = std::max(max_lat, std::hypot(e.e[0], e.e[1]));
  }
  std::printf(
      "sequence h %.2f→%.2f m: peak lateral speed %.2f m/s, %d frames, lost %d, wrap errors "
      "%d (eq. 10: %d), worst lateral error %.2f mm\n",
      h0, h1, peak, frames, lost, wraps, eq10_wraps, max_lat * 1e3);
  EXPECT_GE(peak, 0.6);
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(wraps, 0);
  EXPECT_EQ(eq10_wraps, 0);
  EXPECT_LT(max_lat, 3e-3);
}

TEST(MoireUnwrap, ContinuousSequenceAt0p6MetresPerSecond) {
  Rig rig;
  run_sequence(rig, 0.58, 0.50, 0.051, 0.02, 3.0, 75);
  // Low: the fine fringe stands for 37 mm here, so 20 mm per frame is past half of it.
  run_sequence(rig, 0.36, 0.34, 0.051, 0.0, 0.5, 45);
}

TEST(MoireUnwrap, SingleFramesWithNoHistoryAcrossTheEnvelope) {
  Rig rig;
  std::mt19937_64 rng(41);
  int wraps = 0, eq10_wraps = 0, frames = 0;
  for (double tilt : {5.0, 30.0}) {
    for (const auto& band : {std::pair{0.30, 0.45}, std::pair{0.45, 0.65}, std::pair{0.65, 0.90}}) {
      test::SceneClass c;
      c.tilt_max_deg = tilt;
      c.altitude_lo_m = band.first;
      c.altitude_hi_m = band.second;
      for (int i = 0; i < 6; ++i) {
        const test::Scene s = test::random_scene(rng, c, rig.cam.model, rig.mt);
        rig.est.reset();
        const VisionMeasurement m = rig.run(s.request, 0, 0);
        ASSERT_TRUE(m.ok());
        ++frames;
        for (int w = 0; w < kWindowCount; ++w) {
          const double err = start_phase_error(rig, m, w, s.truth);
          wraps += std::abs(err) < kDetPi ? 0 : 1;
          EXPECT_LT(std::abs(err), kDetPi)
              << kWindowNames[static_cast<std::size_t>(w)] << " tilt " << tilt;
        }
        // The paper's rule with no history: coarse n from the lights, fine n from the coarse.
        eq10_wraps += eq10_wrap_error(rig, s.truth, 0) ? 1 : 0;
        eq10_wraps += eq10_wrap_error(rig, s.truth, 1) ? 1 : 0;
        // The fine wrap at the principal point came from the coarse grating alone.
        EXPECT_EQ(rig.est.detail().source[0], AttitudeSource::kFine);
        EXPECT_EQ(rig.est.detail().source[1], AttitudeSource::kFine);
      }
    }
  }
  std::printf("%d single frames: wrap errors %d, eq. 10 wrap errors %d\n", frames, wraps,
              eq10_wraps);
  EXPECT_EQ(wraps, 0);
  EXPECT_EQ(eq10_wraps, 0);
}

}  // namespace
}  // namespace deckhand::moire
