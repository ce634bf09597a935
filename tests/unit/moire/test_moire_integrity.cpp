// Issue 18 for the moiré estimator: history is a prior with a stated validity, never an
// override; an in-frame cross-check against the lights-only PnP; a σ that keeps its promise.
//   (a) a seeded shuffle of a render sweep, replayed through one estimator, gives per-frame the
//       results each frame gives alone;
//   (b) runs of 1–6 frames of a fast trajectory with 1–10 s gaps: the same, and no wrong ok;
//   (c) σ calibration per axis and altitude band on held-out seeds (median |e|/σ in 0.4–1.0,
//       ≥ 99.9 % within 5σ), and the same check fails for σ 2× too large or too small;
//   (d) a frame behind a plausible but wrong history (last frame 20 cm and 15° away) is right
//       or lost, under the default motion bounds and under bounds that wrongly allow it.
#include <gtest/gtest.h>

#include <algorithm>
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
  MoireEstimator est;
  std::vector<std::uint8_t> frame = std::vector<std::uint8_t>(renderer.frame_bytes());
  explicit Rig(const MoireSettings& s = {})
      : est(cam.model, cam.sensor, mt, CameraMount::spec_default(), s) {}
  ImageView view() const {
    return make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
  }
  VisionMeasurement run(const render::RenderRequest& r, std::uint64_t n, std::int64_t t) {
    renderer.render_into(r, frame);
    return est.process(view(), n, t);
  }
};

MoireSettings hover_bounds() {
  MoireSettings s;
  s.motion.max_speed_m_s = 0.3;
  s.motion.max_angular_rate_rad_s = deg_to_rad(30.0);
  return s;
}

// Same status and, when ok, the same pose within the tracking noise (the search region can move
// a centroid's last bits; nothing else may differ).
void expect_same(const VisionMeasurement& a, const VisionMeasurement& b, const char* what,
                 std::size_t i) {
  ASSERT_EQ(a.ok(), b.ok()) << what << " frame " << i << " flags " << std::hex << a.flags << " / "
                            << b.flags;
  if (!a.ok()) {
    return;
  }
  const test::PoseError e = test::pose_error(a.target_from_body, b.target_from_body);
  EXPECT_LT(std::hypot(e.e[0], e.e[1]), 5e-5) << what << " frame " << i;
  EXPECT_LT(std::abs(e.e[2]), 5e-5) << what << " frame " << i;
  for (int k = 3; k < 6; ++k) {
    EXPECT_LT(std::abs(e.e[k]), 0.005) << what << " frame " << i << " axis " << k;
  }
}

bool wrong(const VisionMeasurement& m, const Pose& truth) {
  const test::PoseError e = test::pose_error(m.target_from_body, truth);
  return std::hypot(e.e[0], e.e[1]) > 0.01 || std::abs(e.e[3]) > 1.0 || std::abs(e.e[4]) > 1.0;
}

// (a) Independent poses in a seeded random order, 33 ms apart: every jump is a re-acquisition.
TEST(MoireIntegrity, ShuffledSweepEqualsNoHistory) {
  std::mt19937_64 rng(1801);
  std::vector<test::Scene> scenes;
  for (double tilt : {5.0, 30.0}) {
    for (const auto& band : {std::pair{0.30, 0.51}, std::pair{0.51, 0.66}, std::pair{0.66, 0.90}}) {
      test::SceneClass c;
      c.tilt_max_deg = tilt;
      c.altitude_lo_m = band.first;
      c.altitude_hi_m = band.second;
      for (int i = 0; i < 5; ++i) {
        scenes.push_back(
            test::random_scene(rng, c, test::cam_moire().model, test::moire_of(test::mt1())));
      }
    }
  }
  std::shuffle(scenes.begin(), scenes.end(), rng);
  for (const MoireSettings& set : {MoireSettings{}, hover_bounds()}) {
    Rig alone(set), tracked(set);
    int wrong_ok = 0, ok = 0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      alone.est.reset();
      const VisionMeasurement a = alone.run(scenes[i].request, i, 0);
      const VisionMeasurement t =
          tracked.run(scenes[i].request, i, static_cast<std::int64_t>(i) * 33'333'333);
      expect_same(t, a, "shuffled sweep", i);
      ok += t.ok() ? 1 : 0;
      wrong_ok += t.ok() && wrong(t, scenes[i].truth) ? 1 : 0;
    }
    std::printf("shuffled sweep (max speed %.1f m/s): %d of %zu ok, %d wrong\n",
                set.motion.max_speed_m_s, ok, scenes.size(), wrong_ok);
    EXPECT_EQ(wrong_ok, 0);
    EXPECT_GE(ok, static_cast<int>(scenes.size()) - 1);
  }
}

// (b) A fast flight (peaks 1 m/s, 40°/s) seen in runs of 1–6 frames at 30 fps with 1–10 s gaps.
TEST(MoireIntegrity, RunsWithGapsOfAFastFlight) {
  auto pose_at = [](double t) {
    const double h = 0.56 + 0.18 * std::sin(0.31 * t);
    return test::pose_from(0.11 * h * std::sin(2.3 * t), 0.11 * h * std::sin(1.7 * t + 0.7), -h,
                           14.0 * std::sin(0.9 * t), -14.0 * std::sin(0.7 * t + 1.1),
                           80.0 * std::sin(0.35 * t));
  };
  std::uniform_int_distribution<int> run_len(1, 6);
  std::uniform_real_distribution<double> gap(1.0, 10.0);
  for (const MoireSettings& set : {MoireSettings{}, hover_bounds()}) {
    std::mt19937_64 rng(1802);
    Rig alone(set), tracked(set);
    double t = 0;
    int frames = 0, ok = 0, wrong_ok = 0, dropped = 0;
    for (int run = 0; run < 8; ++run) {
      t += gap(rng);
      const int n = run_len(rng);
      for (int k = 0; k < n; ++k, t += 1.0 / 30.0) {
        const Pose truth = pose_at(t);
        if (!test::lights_in_view(tracked.cam.model, tracked.mt, truth, 6.0)) {
          continue;
        }
        render::RenderRequest req;
        req.target_from_body = truth;
        req.target_from_body_end = pose_at(t + 0.004);
        req.seed = 500 + static_cast<std::uint64_t>(frames);
        req.moire.lights = render::random_light_appearance(88, 1.2e-3, 0.3);
        const std::int64_t t_ns = std::llround(t * 1e9);
        alone.est.reset();
        const VisionMeasurement a = alone.run(req, static_cast<std::uint64_t>(frames), t_ns);
        const VisionMeasurement m = tracked.run(req, static_cast<std::uint64_t>(frames), t_ns);
        expect_same(m, a, "gaps", static_cast<std::size_t>(frames));
        if (k == 0 && frames > 0) {
          // After a gap of ≥ 1 s no bound keeps anything: a first frame, and it says so.
          EXPECT_FALSE(tracked.est.detail().prior.usable);
          EXPECT_NE(m.flags & kFlagHistoryDropped, 0u)
              << "frame " << frames << " had history " << tracked.est.detail().prior.had_history;
        }
        dropped += (m.flags & kFlagHistoryDropped) != 0 ? 1 : 0;
        ++frames;
        ok += m.ok() ? 1 : 0;
        wrong_ok += m.ok() && wrong(m, truth) ? 1 : 0;
      }
    }
    std::printf("gap runs (max speed %.1f m/s): %d frames, %d ok, %d wrong, history dropped %d\n",
                set.motion.max_speed_m_s, frames, ok, wrong_ok, dropped);
    EXPECT_GE(frames, 12);
    EXPECT_EQ(wrong_ok, 0);
    EXPECT_EQ(ok, frames);
    EXPECT_GE(dropped, 3);
  }
}

// (c) σ per axis and altitude band, on seeds the calibration never saw (it used 7).
struct SigmaVerdict {
  bool ok = true;
  std::string why;
};
// min_within: the issue asks 99.9 % of errors inside 5σ; 64 frames per band resolve 98.4 %
// (one frame), so the test allows one and bench/moire/moire_accuracy --sigma measures the rest.
SigmaVerdict judge_sigma(const std::vector<double> (&ratio)[3][6], double scale,
                         double min_within = 0.98) {
  SigmaVerdict v;
  static const char* axes[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int b = 0; b < 3; ++b) {
    for (int a = 0; a < 6; ++a) {
      std::vector<double> r = ratio[b][a];
      for (double& q : r) {
        q /= scale;  // the ratios a σ `scale` times the reported one would give
      }
      std::sort(r.begin(), r.end());
      const double median = r[r.size() / 2];
      const auto within =
          static_cast<double>(std::upper_bound(r.begin(), r.end(), 5.0) - r.begin()) /
          static_cast<double>(r.size());
      if (median < 0.4 || median > 1.0 || within < min_within) {
        v.ok = false;
        char line[160];
        std::snprintf(line, sizeof line, "band %d %s: median %.2f, within 5σ %.1f %%; ", b, axes[a],
                      median, 100.0 * within);
        v.why += line;
      }
    }
  }
  return v;
}

TEST(MoireIntegrity, SigmaIsCalibratedPerAxisAndBand) {
  Rig rig;
  std::mt19937_64 rng(1803);
  std::vector<double> ratio[3][6];
  constexpr std::array<std::pair<double, double>, 3> kBands{
      {{0.30, 0.51}, {0.51, 0.66}, {0.66, 0.90}}};
  int lost = 0;
  for (int b = 0; b < 3; ++b) {
    for (double tilt : {5.0, 30.0}) {
      test::SceneClass c;
      c.tilt_max_deg = tilt;
      c.altitude_lo_m = kBands[static_cast<std::size_t>(b)].first;
      c.altitude_hi_m = kBands[static_cast<std::size_t>(b)].second;
      for (int i = 0; i < 32; ++i) {
        const test::Scene s = test::random_scene(rng, c, rig.cam.model, rig.mt);
        rig.est.reset();
        const VisionMeasurement m = rig.run(s.request, 0, 0);
        if (!m.ok()) {
          ++lost;
          std::printf("lost: band %d tilt %g flags %x cross-check %.2f\n", b, tilt, m.flags,
                      m.extra[kColCrossCheck]);
          continue;
        }
        const test::PoseError e = test::pose_error(m.target_from_body, s.truth);
        for (int a = 0; a < 6; ++a) {
          const double err = a < 3 ? e.e[a] : deg_to_rad(e.e[a]);
          ratio[b][a].push_back(std::abs(err) / std::sqrt(m.covariance(a, a)));
        }
      }
    }
  }
  EXPECT_LE(lost, 1);
  for (int b = 0; b < 3; ++b) {
    std::printf("band %d median |e|/σ:", b);
    for (int a = 0; a < 6; ++a) {
      std::vector<double> r = ratio[b][a];
      std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
      std::printf(" %.2f", r[r.size() / 2]);
    }
    std::printf("\n");
  }
  const SigmaVerdict honest = judge_sigma(ratio, 1.0);
  EXPECT_TRUE(honest.ok) << honest.why;
  // The check has teeth: σ twice too large or too small fails it.
  EXPECT_FALSE(judge_sigma(ratio, 2.0).ok);
  EXPECT_FALSE(judge_sigma(ratio, 0.5).ok);
}

// (d) A plausible but wrong history: last frame 20 cm and 15° away, 33 ms before.
TEST(MoireIntegrity, WrongHistoryGivesTheRightPoseOrLost) {
  std::mt19937_64 rng(1804);
  test::SceneClass c;
  c.tilt_max_deg = 20;
  c.altitude_lo_m = 0.45;
  c.altitude_hi_m = 0.85;
  int cases = 0, ok = 0;
  for (const MoireSettings& set : {MoireSettings{}, hover_bounds()}) {
    Rig rig(set);
    for (int i = 0; i < 10; ++i) {
      const test::Scene now = test::random_scene(rng, c, rig.cam.model, rig.mt);
      // The history: the same scene 20 cm off laterally and turned 15° about a tilted axis.
      test::Scene before = now;
      const double dir = 1.1 * i;
      before.truth.p += Vec3(0.2 * std::cos(dir), 0.2 * std::sin(dir), 0.0);
      before.truth.R = mul3(before.truth.R, rotation_exp(Vec3(0.2, 0.15, 0.17) *
                                                         (deg_to_rad(15.0) / std::sqrt(0.0914))));
      before.request.target_from_body = before.truth;
      before.request.target_from_body_end.reset();
      if (!test::lights_in_view(rig.cam.model, rig.mt, before.truth, 8.0)) {
        continue;
      }
      for (int variant = 0; variant < 2; ++variant) {
        // Variant 1 hides light E in the frame (four lights: labels could come from history).
        test::Scene cur = now;
        if (variant == 1) {
          cur.request.moire.lights[4].brightness = 0.0;
        }
        rig.est.reset();
        ASSERT_TRUE(rig.run(before.request, 0, 0).ok());
        const VisionMeasurement m = rig.run(cur.request, 1, 33'333'333);
        ++cases;
        if (m.ok()) {
          ++ok;
          EXPECT_FALSE(wrong(m, cur.truth))
              << "a confident wrong pose behind a wrong history, case " << i << " variant "
              << variant << " flags " << std::hex << m.flags;
        }
      }
    }
  }
  std::printf("wrong history: %d cases, %d ok (all right), the rest lost\n", cases, ok);
  EXPECT_GE(cases, 12);
  EXPECT_GE(ok, cases / 2);
}

// The cross-check catches a wrong fine wrap that a valid-looking history forced, and resolves it
// from the frame. Both coarse windows are hidden, so continuity decides the fine wrap; the last
// frame was the same view rolled by two fine fringes of tilt (14.2°) 33 ms earlier — outside what
// the hover bounds allow, but the estimator cannot know the bound is wrong: only the frame can.
TEST(MoireIntegrity, CrossCheckResolvesAWrongWrapFromTheFrame) {
  Rig rig(hover_bounds());
  render::RenderRequest cur;
  cur.target_from_body = test::pose_from(0.01, -0.005, -0.55, 2.0, -1.0, 30.0);
  cur.seed = 77;
  cur.moire.lights = render::random_light_appearance(9, 1.2e-3, 0.3);
  render::RenderRequest last = cur;
  last.target_from_body = test::pose_from(0.01, -0.005, -0.55, 2.0 + 14.2, -1.0, 30.0);
  cur.moire.occluders.push_back(
      {Vec2(-0.105, 0.065), Vec2(0.105, 0.065), Vec2(0.105, 0.105), Vec2(-0.105, 0.105)});
  cur.moire.occluders.push_back(
      {Vec2(-0.105, -0.07), Vec2(-0.065, -0.07), Vec2(-0.065, 0.07), Vec2(-0.105, 0.07)});
  ASSERT_TRUE(rig.run(last, 0, 0).ok());
  const VisionMeasurement m = rig.run(cur, 1, 33'333'333);
  ASSERT_TRUE(m.ok());
  EXPECT_FALSE(wrong(m, cur.target_from_body));
  // The pose is the re-solve's (no history): its flags are that frame's.
  EXPECT_NE(m.flags & kFlagCrossCheckResolved, 0u) << std::hex << m.flags;
  EXPECT_LT(m.extra[kColCrossCheck], 4.0);
  // The same frame alone needs no resolution and gives the same pose.
  rig.est.reset();
  const VisionMeasurement alone = rig.run(cur, 2, 0);
  ASSERT_TRUE(alone.ok());
  EXPECT_EQ(alone.flags & kFlagCrossCheckResolved, 0u);
  expect_same(m, alone, "resolved vs alone", 0);
}

}  // namespace
}  // namespace deckhand::moire

namespace deckhand::moire {
namespace {

// (e) The IMU's tilt (set_attitude_hint) beside the lights' for the coarse wraps. At 1 m with
// hotspots of up to 4 mm the lights' tilt is up to 10° off — past the coarse grating's half
// fringe (≈7°), where the lights alone can pick the wrong wrap and the pose is 10–30 cm and 14°
// off with a σ of millimetres (campaign-mt1 seed 2, docs/simulation.md). With a hint 1° off the
// truth every ok frame is right; a hint 8° off is right or lost; a hint 25° off (a tilted
// board, a wrong unit), a stale one or imu_tilt_sigma_deg = 0 is not used: the frame gives what
// it gives with no hint, bit for bit.
TEST(MoireIntegrity, ImuTiltPicksTheCoarseWrapTheLightsCannot) {
  Rig rig;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> ut(-3.0, 3.0), uyaw(-180.0, 180.0), us(-1.0, 1.0),
      uh(0.95, 1.05);
  int ok_plain = 0, wrong_plain = 0, ok_hint = 0, wrong_hint = 0, hard = 0, used = 0, ok_off = 0,
      n_off = 0;
  double worst_lights_tilt_deg = 0;
  constexpr int kFrames = 40;
  for (int i = 0; i < kFrames; ++i) {
    const double h = uh(rng), roll = ut(rng), pitch = ut(rng), yaw = uyaw(rng);
    const Pose T_B = test::pose_from(0.08 * us(rng), 0.08 * us(rng), -h, roll, pitch, yaw);
    render::RenderRequest r;
    r.target_from_body = T_B;
    r.seed = rng();
    r.scene_seed = 7;
    r.noise = true;
    r.supersample = 2;
    r.moire.lights = render::random_light_appearance(rng(), 4.0e-3, 0.2);
    const std::int64_t t = 1'000'000'000 + i * 33'000'000LL;
    rig.renderer.render_into(r, rig.frame);
    auto wrong = [&](const VisionMeasurement& m) {
      const test::PoseError e = test::pose_error(m.target_from_body, T_B);
      return std::hypot(e.e[0], e.e[1]) > 0.02 || std::hypot(e.e[3], e.e[4]) > 1.0;  // m, °
    };
    rig.est.reset();
    MoireEstimator fresh(rig.cam.model, rig.cam.sensor, rig.mt, CameraMount::spec_default(), {});
    const VisionMeasurement plain = fresh.process(rig.view(), i, t);
    if (plain.ok()) {
      ++ok_plain;
      wrong_plain += wrong(plain) ? 1 : 0;
      const double lights_tilt =
          std::hypot(plain.extra[kColPnpRoll] - roll, plain.extra[kColPnpPitch] - pitch);
      worst_lights_tilt_deg = std::max(worst_lights_tilt_deg, lights_tilt);
      hard += lights_tilt > 7.0 ? 1 : 0;
    }
    // The IMU 1° off in roll and pitch, sampled 2 ms after the exposure.
    MoireEstimator hinted(rig.cam.model, rig.cam.sensor, rig.mt, CameraMount::spec_default(), {});
    hinted.set_attitude_hint({deg_to_rad(roll + 1.0), deg_to_rad(pitch - 1.0), 0.3}, t + 2'000'000);
    const VisionMeasurement m = hinted.process(rig.view(), i, t);
    if (m.ok()) {
      ++ok_hint;
      used += (m.flags & kMoireFlagTiltFromImu) != 0 ? 1 : 0;
      if (wrong(m)) {
        ++wrong_hint;
        const test::PoseError e = test::pose_error(m.target_from_body, T_B);
        ADD_FAILURE() << "frame " << i << " ok with the hint and wrong: lateral "
                      << std::hypot(e.e[0], e.e[1]) * 100 << " cm, flags " << std::hex << m.flags;
      }
    }
    // A board 8° from level (or an IMU that far off), and imu_tilt_sigma_deg saying so (6°),
    // where the lights alone are within 5° (what realistic hotspots give): right or lost,
    // never wrong. (With the default 2° such a hint breaks its promise; where the lights are
    // 10° off and the IMU 8°, nothing in the frame can tell the wraps apart.)
    double lights_err = 1e9;
    if (plain.ok()) {
      lights_err = std::hypot(plain.extra[kColPnpRoll] - roll, plain.extra[kColPnpPitch] - pitch);
    }
    if (lights_err < 5.0) {
      MoireSettings told;
      told.imu_tilt_sigma_rad = deg_to_rad(6.0);
      MoireEstimator off(rig.cam.model, rig.cam.sensor, rig.mt, CameraMount::spec_default(), told);
      off.set_attitude_hint({deg_to_rad(roll + 8.0), deg_to_rad(pitch - 3.0), 0.0}, t);
      const VisionMeasurement o = off.process(rig.view(), i, t);
      EXPECT_FALSE(o.ok() && wrong(o)) << "frame " << i << ": a hint 8° off made a wrong ok pose"
                                       << " (lights " << lights_err << "° off)";
      ok_off += o.ok() ? 1 : 0;
      ++n_off;
    }
    // Hints that must not be used: the frame's own result, bit for bit.
    for (int k = 0; k < 3; ++k) {
      MoireSettings set;
      if (k == 2) {
        set.imu_tilt_sigma_rad = 0.0;
      }
      MoireEstimator other(rig.cam.model, rig.cam.sensor, rig.mt, CameraMount::spec_default(), set);
      if (k == 0) {
        other.set_attitude_hint({deg_to_rad(roll + 25.0), deg_to_rad(pitch), 0.0}, t);
      } else {
        other.set_attitude_hint({deg_to_rad(roll), deg_to_rad(pitch), 0.0}, t - 50'000'000);
      }
      const VisionMeasurement o = other.process(rig.view(), i, t);
      ASSERT_EQ(o.ok(), plain.ok()) << "frame " << i << " case " << k;
      EXPECT_EQ(o.flags & kMoireFlagTiltFromImu, 0u) << "frame " << i << " case " << k;
      if (o.ok()) {
        EXPECT_EQ(o.target_from_body.p, plain.target_from_body.p) << "frame " << i << " case " << k;
        EXPECT_EQ(o.target_from_body.R, plain.target_from_body.R) << "frame " << i << " case " << k;
      }
    }
  }
  std::printf(
      "IMU tilt prior, %d frames at 1 m, hotspots ≤ 4 mm: lights' tilt error up to %.1f° (%d "
      "frames > 7°); no hint %d ok, %d wrong; hint %d ok (%d used it), %d wrong; hint 8° off "
      "%d of %d ok, none wrong\n",
      kFrames, worst_lights_tilt_deg, hard, ok_plain, wrong_plain, ok_hint, used, wrong_hint,
      ok_off, n_off);
  EXPECT_GE(hard, 2) << "the set must hold frames whose lights alone are past the half fringe";
  EXPECT_EQ(wrong_hint, 0);
  EXPECT_GE(ok_hint, kFrames * 9 / 10);
  EXPECT_GE(used, ok_hint * 9 / 10);
}

}  // namespace
}  // namespace deckhand::moire
