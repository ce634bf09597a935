// The loop renderer (issue 20, render/loop_renderer.h): the simulator's camera path. What it
// shortcuts is checked against the full renderer and the closed-form optics, and the
// estimators' own accuracy tests are run on its frames: the moiré estimator's bounds of
// MoireAccuracy.BoundsAndTwiceBetterThanLightsOnlyPnp and its unwrapping sequence
// (tests/unit/moire/test_moire_accuracy.cpp), the H estimator's HMarkerAccuracy.CleanMeetsTheGoal
// (tests/unit/hmarker/test_accuracy.cpp). Label slow: a few hundred frames with vision.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/alloc_counter.h"
#include "evaluate.h"
#include "render/loop_renderer.h"
#include "render/renderer.h"
#include "scenarios.h"
#include "tests/unit/moire/moire_scenes.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/nested/nested_factory.h"

namespace deckhand::render {
namespace {

const std::string kSrc = DECKHAND_SOURCE_DIR;

CameraFile pelican() {
  return load_camera_file(kSrc + "/config/cameras/cam-pelican.toml");
}
TargetFile h1() {
  return load_target_file(kSrc + "/config/targets/h1.toml");
}
TargetFile h1n() {
  return load_target_file(kSrc + "/config/targets/h1-nested.toml");
}

struct Diff {
  double mean_abs = 0.0;     // DN, over every byte
  double p99_abs = 0.0;      // DN
  double mean_signed = 0.0;  // loop − full
};

Diff compare(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  std::vector<int> d(a.size());
  double sum = 0.0, sum_signed = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d[i] = std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
    sum += d[i];
    sum_signed += static_cast<int>(a[i]) - static_cast<int>(b[i]);
  }
  std::sort(d.begin(), d.end());
  Diff r;
  r.mean_abs = sum / static_cast<double>(a.size());
  r.mean_signed = sum_signed / static_cast<double>(a.size());
  r.p99_abs = d[d.size() * 99 / 100];
  return r;
}

RenderRequest noise_free(const Pose& body) {
  RenderRequest r;
  r.target_from_body = body;
  r.noise = false;
  r.scene_seed = 3;
  r.supersample = 2;
  return r;
}

// Noise-free frames of both targets at the heights the campaigns fly: the loop renderer's
// closed-form edges, interpolated plane and 8-px texture against the full renderer's 2×2
// supersampling and PSF pass. Most bytes agree within a DN or two; the differences sit on the
// edges (the blur's shape) and in the texture's finest detail.
TEST(LoopRenderer, NoiseFreeFramesAgreeWithTheFullRenderer) {
  struct Case {
    CameraFile cam;
    TargetFile tgt;
    Pose body;
    const char* what;
  };
  const std::vector<Case> cases = {
      {pelican(), h1(), moire::test::pose_from(0.03, -0.02, -2.5, 2, -1, 30), "H-1 2.5 m"},
      {pelican(), h1(), moire::test::pose_from(0.01, 0.02, -1.0, -3, 2, 100), "H-1 1.0 m"},
      {pelican(), h1(), moire::test::pose_from(0.0, 0.01, -0.45, 1, 1, -20), "H-1 0.45 m"},
      // H-1N's inner H (ink on the crossbar) where the nested estimator reads it.
      {pelican(), h1n(), moire::test::pose_from(0.004, -0.003, -0.30, 2, -1, 25), "H-1N 0.30 m"},
      {pelican(), h1n(), moire::test::pose_from(0.002, 0.004, -0.15, -1, 2, -60), "H-1N 0.15 m"},
      {moire::test::cam_moire(), moire::test::mt1(),
       moire::test::pose_from(0.02, 0.03, -0.9, 2, -2, 60), "MT-1 0.9 m"},
      {moire::test::cam_moire(), moire::test::mt1(),
       moire::test::pose_from(0.0, 0.02, -0.4, -1, 3, 10), "MT-1 0.4 m"},
  };
  for (const Case& c : cases) {
    Renderer full(c.cam, c.tgt);
    LoopRenderer loop(c.cam, c.tgt);
    const RenderRequest req = noise_free(c.body);
    std::vector<std::uint8_t> a(loop.frame_bytes());
    loop.render_into(req, a);
    const Diff d = compare(a, full.render(req));
    std::printf("%-10s loop vs full, noise-free: mean |Δ| %.2f DN, p99 %.0f DN, bias %+.2f DN\n",
                c.what, d.mean_abs, d.p99_abs, d.mean_signed);
    EXPECT_LT(d.mean_abs, 2.0) << c.what;
    EXPECT_LT(d.p99_abs, 16.0) << c.what;
    EXPECT_LT(std::abs(d.mean_signed), 1.0) << c.what;
  }
}

// An edge's blurred profile: across the H's edges, along image rows, each renderer's crossing of
// the level halfway between its own plateaus 6 px either side (the textures differ in their
// finest detail, which moves a fixed level's crossing), within 0.1 px of each other.
TEST(LoopRenderer, EdgesCrossAtTheSamePlaceAsTheFullRenderers) {
  const CameraFile cam = pelican();
  const TargetFile tgt = h1();
  Renderer full(cam, tgt);
  LoopRenderer loop(cam, tgt);
  const RenderRequest req = noise_free(moire::test::pose_from(0.0, 0.0, -1.2, 0, 0, 0));
  std::vector<std::uint8_t> a(loop.frame_bytes());
  loop.render_into(req, a);
  const std::vector<std::uint8_t> b = full.render(req);
  int rows = 0;
  double worst = 0.0;
  for (int y = 100; y < 380; y += 20) {
    // Crossings of the half level between the deck (~40) and the paint (~230).
    auto crossings = [&](const std::vector<std::uint8_t>& f) {
      std::vector<double> xs;
      auto at = [&](int x) {
        return static_cast<double>(f[static_cast<std::size_t>(y) * 752 + x]);
      };
      for (int x = 7; x < 752 - 7; ++x) {
        const double p = at(x - 1), q = at(x);
        if ((p - 135.0) * (q - 135.0) >= 0.0) {
          continue;
        }
        const double half = 0.5 * (at(x - 7) + at(x + 6));
        // The crossing of the half level nearest to x.
        for (int k = x - 3; k <= x + 3; ++k) {
          const double u = at(k - 1), v = at(k);
          if ((u - half) * (v - half) < 0.0) {
            xs.push_back(k - 1 + (half - u) / (v - u));
            break;
          }
        }
      }
      return xs;
    };
    const std::vector<double> ca = crossings(a), cb = crossings(b);
    if (ca.size() != cb.size() || ca.empty()) {
      continue;
    }
    ++rows;
    for (std::size_t k = 0; k < ca.size(); ++k) {
      worst = std::max(worst, std::abs(ca[k] - cb[k]));
    }
  }
  std::printf("edge crossings: %d rows, worst difference %.3f px\n", rows, worst);
  EXPECT_GE(rows, 8);
  EXPECT_LT(worst, 0.1);
}

// The noise the table gives: on the flat deck the loop renderer's σ matches the full renderer's
// (the same sensor model) within 5 %, GREY and YUYV luma, and it changes from frame to frame.
TEST(LoopRenderer, NoiseHasTheSensorModelsSigma) {
  for (bool yuyv : {false, true}) {
    CameraFile cam = yuyv ? moire::test::cam_moire() : pelican();
    TargetFile tgt = yuyv ? moire::test::mt1() : h1();
    Renderer full(cam, tgt);
    LoopRenderer loop(cam, tgt);
    RenderRequest req = noise_free(moire::test::pose_from(1.5, 1.5, -1.0, 0, 0, 0));  // floor
    std::vector<std::uint8_t> clean(loop.frame_bytes()), noisy(loop.frame_bytes());
    loop.render_into(req, clean);
    const std::vector<std::uint8_t> full_clean = full.render(req);
    req.noise = true;
    req.seed = 11;
    loop.render_into(req, noisy);
    const std::vector<std::uint8_t> full_noisy = full.render(req);
    auto sigma = [&](const std::vector<std::uint8_t>& n, const std::vector<std::uint8_t>& c) {
      double s2 = 0.0;
      std::size_t k = 0;
      for (std::size_t i = 0; i < n.size(); i += yuyv ? 2 : 1) {  // YUYV: the luma bytes
        const double d = static_cast<double>(n[i]) - static_cast<double>(c[i]);
        s2 += d * d;
        ++k;
      }
      return std::sqrt(s2 / static_cast<double>(k));
    };
    const double sl = sigma(noisy, clean), sf = sigma(full_noisy, full_clean);
    std::printf("%s noise σ: loop %.3f DN, full %.3f DN\n", yuyv ? "YUYV Y" : "GREY", sl, sf);
    EXPECT_NEAR(sl, sf, 0.05 * sf);
    std::vector<std::uint8_t> again(loop.frame_bytes());
    req.seed = 12;
    loop.render_into(req, again);
    EXPECT_NE(again, noisy) << "a new seed, new noise";
  }
}

TEST(LoopRenderer, SameRequestSameBytesAndNoAllocation) {
  const CameraFile cam = pelican();
  LoopRenderer loop(cam, h1());
  RenderRequest req = noise_free(moire::test::pose_from(0.1, 0.0, -1.5, 2, 3, 45));
  req.noise = true;
  req.seed = 5;
  req.target_from_body_end = moire::test::pose_from(0.1004, 0.0, -1.5, 2, 3, 45.1);
  std::vector<std::uint8_t> a(loop.frame_bytes()), b(loop.frame_bytes());
  loop.render_into(req, a);
  {
    AllocationScope scope;
    loop.render_into(req, b);
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_EQ(a, b);
}

TEST(LoopRenderer, RefusesWhatItDoesNotModel) {
  LoopRenderer loop(pelican(), h1());
  std::vector<std::uint8_t> out(loop.frame_bytes());
  RenderRequest req = noise_free(moire::test::pose_from(0, 0, -1.5, 0, 0, 0));
  req.h.clutter_count = 3;
  EXPECT_THROW(loop.render_into(req, out), std::invalid_argument);
  req.h.clutter_count = 0;
  req.h.occluders.push_back({Vec2(0, 0), Vec2(0.1, 0), Vec2(0.1, 0.1)});
  EXPECT_THROW(loop.render_into(req, out), std::invalid_argument);
  std::vector<std::uint8_t> small(10);
  req.h.occluders.clear();
  EXPECT_THROW(loop.render_into(req, small), std::invalid_argument);
}

// MoireAccuracy.BoundsAndTwiceBetterThanLightsOnlyPnp on loop frames: the same scenes (seed 31,
// realistic lights and motion blur), the same bounds.
TEST(LoopRendererEstimators, MoireAccuracyBounds) {
  const CameraFile cam = moire::test::cam_moire();
  const TargetFile tf = moire::test::mt1();
  const MoireTarget& mt = moire::test::moire_of(tf);
  LoopRenderer loop(cam, tf);
  moire::MoireEstimator est(cam.model, cam.sensor, mt, CameraMount::spec_default(),
                            moire::MoireSettings{});
  std::vector<std::uint8_t> frame(loop.frame_bytes());
  std::mt19937_64 rng(31);
  for (double tilt : {5.0, 30.0}) {
    moire::test::SceneClass c;
    c.tilt_max_deg = tilt;
    double ss[2][6] = {};
    int n = 0;
    for (int i = 0; i < 24; ++i) {
      const moire::test::Scene s = moire::test::random_scene(rng, c, cam.model, mt);
      est.reset();
      loop.render_into(s.request, frame);
      const VisionMeasurement m =
          est.process(make_view(frame, cam.model.pixel_format(), 640, 480), 0, 0);
      ASSERT_TRUE(m.ok()) << "frame " << i;
      Pose pnp;
      pnp.p = Vec3(m.extra[moire::kColPnpX], m.extra[moire::kColPnpY], m.extra[moire::kColPnpZ]);
      pnp.R = rotation_from_euler({deg_to_rad(m.extra[moire::kColPnpRoll]),
                                   deg_to_rad(m.extra[moire::kColPnpPitch]),
                                   deg_to_rad(m.extra[moire::kColPnpYaw])});
      const moire::test::PoseError e0 = moire::test::pose_error(m.target_from_body, s.truth);
      const moire::test::PoseError e1 = moire::test::pose_error(pnp, s.truth);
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
        "loop frames ±%g°: lateral RMSE moire %.2f mm, PnP %.2f mm; roll/pitch moire %.3f°, PnP "
        "%.3f°; z %.2f mm, yaw %.3f°\n",
        tilt, lat0 * 1e3, lat1 * 1e3, tilt0 / std::sqrt(2), tilt1 / std::sqrt(2), rms(0, 2) * 1e3,
        rms(0, 5));
    EXPECT_LT(2 * lat0, lat1);
    EXPECT_LT(2 * tilt0, tilt1);
    EXPECT_LT(rms(0, 0) * 100 * rms(0, 0) * 100, 0.58 / 4);
    EXPECT_LT(rms(0, 1) * 100 * rms(0, 1) * 100, 0.34 / 4);
    EXPECT_LT(rms(0, 2) * 100 * rms(0, 2) * 100, 2.19 / 4);
    EXPECT_LT(rms(0, 3) * rms(0, 3), 0.27 / 4);
    EXPECT_LT(rms(0, 4) * rms(0, 4), 0.57 / 4);
    EXPECT_LT(rms(0, 5) * rms(0, 5), 0.94 / 4);
    EXPECT_LT(lat0, 1.5e-3);
    EXPECT_LT(tilt0 / std::sqrt(2), 0.06);
  }
}

// HMarkerAccuracy.CleanMeetsTheGoal on loop frames: the same clean sequence (seed 101: 60
// frames, 1.0–2.6 m, deck tilted up to ±15°, any yaw), the same goals.
TEST(LoopRendererEstimators, HMarkerCleanAccuracyGoal) {
  hmarker::test::Scenes scenes(kSrc);
  const auto seq = hmarker::test::make_sequence(hmarker::test::Condition::kClean, 60, 101,
                                                scenes.target, scenes.camera.model);
  LoopRenderer loop(scenes.camera, scenes.target_file);
  hmarker::HMarkerEstimator est(scenes.camera, scenes.target, hmarker::HMarkerSettings{});
  hmarker::test::AccuracyStats st;
  std::vector<std::uint8_t> frame(loop.frame_bytes());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    ASSERT_EQ(seq[i].sensor, 0);
    loop.render_into(seq[i].request, frame);
    const auto m = est.process(make_view(frame, PixelFormat::kGrey, 752, 480), i,
                               static_cast<std::int64_t>(i) * 50'000'000LL);
    st.add(m, seq[i].request.target_from_body);
  }
  std::printf(
      "H-1 clean on loop frames: detected %.3f, RMSE x %.2f y %.2f z %.2f mm, roll %.3f pitch "
      "%.3f yaw %.3f deg\n",
      st.detection_rate(), st.rmse(0) * 1e3, st.rmse(1) * 1e3, st.rmse(2) * 1e3,
      rad_to_deg(st.rmse(3)), rad_to_deg(st.rmse(4)), rad_to_deg(st.rmse(5)));
  EXPECT_GE(st.detection_rate(), 0.98);
  EXPECT_LT(st.rmse(0), 0.003);
  EXPECT_LT(st.rmse(1), 0.003);
  EXPECT_LT(st.rmse(2), 0.003);
  EXPECT_LT(rad_to_deg(st.rmse(3)), 0.1);
  EXPECT_LT(rad_to_deg(st.rmse(4)), 0.1);
  EXPECT_LT(rad_to_deg(st.rmse(5)), 0.05);
}

// H-1N on loop frames: a descent from 0.5 m to 0.1 m over the inner H (on the deck's last
// decimetres the outer H leaves the view): the nested estimator hands over to the inner H and
// reads it to the millimetre, as it does on the full renderer's frames (test_nested_accuracy).
// Without the inner H in the loop's frames (H-1 drawn instead) this finds no inner pose.
TEST(LoopRendererEstimators, NestedHInnerMarkerIsReadToTheDeck) {
  const CameraFile cam = pelican();
  const TargetFile tgt = h1n();
  LoopRenderer loop(cam, tgt);
  const auto est = nested::make_nested_estimator(
      cam, tgt, moire::MoireSettings{}, hmarker::HMarkerSettings{}, nested::NestedConfig{});
  std::vector<std::uint8_t> frame(loop.frame_bytes());
  const int n = 60;
  int inner = 0, ok_low = 0, low = 0;
  double worst_lateral = 0.0, worst_height = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = -0.5 + 0.4 * i / (n - 1);
    const Pose body = moire::test::pose_from(0.004 * std::sin(0.3 * i), -0.003 * std::cos(0.2 * i),
                                             z, 1.5 * std::sin(0.1 * i), -1.0, 20.0 + 0.5 * i);
    RenderRequest req;
    req.target_from_body = body;
    req.scene_seed = 5;
    req.seed = static_cast<std::uint64_t>(i) + 1;
    loop.render_into(req, frame);
    const VisionMeasurement m =
        est->process(make_view(frame, PixelFormat::kGrey, 752, 480), static_cast<std::uint64_t>(i),
                     static_cast<std::int64_t>(i) * 33'000'000LL);
    const bool below = -z < 0.25;  // the outer H no longer whole in view
    low += below ? 1 : 0;
    if (!m.ok()) {
      continue;
    }
    if ((m.flags & kFlagInnerMarker) != 0) {
      ++inner;
    }
    if (below) {
      ++ok_low;
      worst_lateral = std::max(worst_lateral, (m.target_from_body.p - body.p).head<2>().norm());
      worst_height = std::max(worst_height, std::abs(m.target_from_body.p.z() - body.p.z()));
    }
  }
  std::printf(
      "H-1N loop descent 0.5-0.1 m: %d inner poses of %d frames, %d of %d ok below "
      "0.25 m, worst lateral %.2f mm, height %.2f mm\n",
      inner, n, ok_low, low, worst_lateral * 1e3, worst_height * 1e3);
  EXPECT_GE(ok_low, low - 1);
  EXPECT_GE(inner, low - 1);
  EXPECT_LT(worst_lateral, 0.005);
  EXPECT_LT(worst_height, 0.005);
}

}  // namespace
}  // namespace deckhand::render

namespace deckhand::render {
namespace {

// MT-1's light hotspots (the campaigns' [dispersion] light_hotspot_m) move the lights' centroids
// and so the lights-only PnP tilt: the loop renderer must not move them much more than the full
// renderer does. Its rim pixels once carried the hotspot's exp(κ·s) tilt past the disc (1.7× the
// full renderer's tilt error, and campaign-mt1 runs lost to the coarse wraps); now 1.35×, noise
// free, at the campaign's 1 m and 2 mm, any yaw.
TEST(LoopRendererEstimators, LightHotspotsTiltTheLightsAsTheFullRendererDoes) {
  const CameraFile cam = moire::test::cam_moire();
  const TargetFile tf = moire::test::mt1();
  const MoireTarget& mt = moire::test::moire_of(tf);
  LoopRenderer loop(cam, tf);
  Renderer full(cam, tf);
  moire::MoireEstimator est(cam.model, cam.sensor, mt, CameraMount::spec_default(),
                            moire::MoireSettings{});
  std::vector<std::uint8_t> a(loop.frame_bytes()), b(full.frame_bytes());
  double sum_loop = 0, sum_full = 0;
  for (int k = 0; k < 12; ++k) {
    const double roll = 0.77, pitch = -0.7;
    RenderRequest r = noise_free(Pose{
        rotation_from_euler({deg_to_rad(roll), deg_to_rad(pitch), deg_to_rad(-177.7 + 29.0 * k)}),
        Vec3(-0.085, 0.125, -1.047)});
    r.moire.lights = random_light_appearance(1000 + static_cast<std::uint64_t>(k), 0.002, 0.2);
    loop.render_into(r, a);
    full.render_into(r, b);
    double err[2] = {};
    for (int w = 0; w < 2; ++w) {
      est.reset();
      const VisionMeasurement m =
          est.process(make_view(w == 0 ? a : b, cam.model.pixel_format(), 640, 480), 0, 0);
      ASSERT_TRUE(m.ok()) << "case " << k << (w == 0 ? " loop" : " full");
      err[w] = std::hypot(m.extra[moire::kColPnpRoll] - roll, m.extra[moire::kColPnpPitch] - pitch);
    }
    EXPECT_LT(err[0], 1.5 * err[1] + 0.3)
        << "case " << k << ": loop " << err[0] << "°, full " << err[1] << "°";
    sum_loop += err[0];
    sum_full += err[1];
  }
  std::printf("lights-only PnP tilt error with 2 mm hotspots at 1 m: loop %.2f°, full %.2f° mean\n",
              sum_loop / 12, sum_full / 12);
  EXPECT_LT(sum_loop, 1.45 * sum_full);
  EXPECT_GT(sum_loop, 0.7 * sum_full);  // and not less: the campaigns must see the hotspots
}

}  // namespace
}  // namespace deckhand::render
