// Integrity of the H-marker estimator (issue 18), on renderer frames with settings and seeds
// never tuned on:
//  (a) a seeded shuffle of a sweep replayed in one run gives, frame by frame, what the same
//      frames give with no history;
//  (b) runs of 1–6 frames of a fast flight with 1–10 s gaps;
//  (c) σ per axis and altitude band (test_integrity_sigma.cpp);
//  (d) a frame after a plausible but wrong history (the last frame 20 cm and 15° away) gives the
//      right pose or `lost`;
// and the cross-check's flags on a frame whose IPPE branch was forced wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/alloc_counter.h"
#include "dump_eval.h"
#include "evaluate.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

namespace deckhand::hmarker {
namespace {

using test::Condition;
using test::FrameResult;
using test::FrameSet;

test::Scenes& scenes() {
  static test::Scenes s(DECKHAND_SOURCE_DIR);
  return s;
}

FrameSet render_set(const std::vector<test::Frame>& seq) {
  FrameSet set;
  set.width = 752;
  set.height = 480;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    set.frames.push_back(scenes().render(seq[i]));
    set.t_ns.push_back(static_cast<std::int64_t>(i) * 50'000'000);
    set.truth.push_back(seq[i].request.target_from_body);
  }
  return set;
}

std::vector<std::size_t> in_order(std::size_t n) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = i;
  }
  return v;
}

double lateral_cm(const test::PoseError& e) {
  return 100 * std::hypot(e.x_m, e.y_m);
}

// The goals of issue 18 for one ok frame: lateral ≤ 2 cm, roll/pitch ≤ 1°, yaw (modulo the half
// turn, which pose_error takes care of) ≤ 1°.
void expect_true_pose(const FrameResult& r, const char* what) {
  ASSERT_TRUE(r.m.ok());
  EXPECT_LT(lateral_cm(r.e), 2.0) << what << " frame " << r.index;
  EXPECT_LT(std::abs(rad_to_deg(r.e.roll_rad)), 1.0) << what << " frame " << r.index;
  EXPECT_LT(std::abs(rad_to_deg(r.e.pitch_rad)), 1.0) << what << " frame " << r.index;
  EXPECT_LT(std::abs(rad_to_deg(r.e.yaw_rad)), 1.0) << what << " frame " << r.index;
}

// Two results of one frame agree "within the tracking noise": the same status and, when ok, the
// same pose to 3 σ (and 1 mm / 0.05° for the easy ones), modulo the half turn.
void expect_same(const FrameResult& a, const FrameResult& b, const char* what) {
  ASSERT_EQ(a.index, b.index);
  EXPECT_EQ(a.m.ok(), b.m.ok()) << what << " frame " << a.index << " flags " << std::hex
                                << a.m.flags << " / " << b.m.flags;
  if (!a.m.ok() || !b.m.ok()) {
    return;
  }
  for (int k = 0; k < 6; ++k) {
    const double d = test::error_of(a.e, k) - test::error_of(b.e, k);
    const double s = std::sqrt(a.m.covariance(k, k) + b.m.covariance(k, k));
    const double floor = k < 3 ? 1e-3 : deg_to_rad(0.05);
    EXPECT_LT(std::abs(d), std::max(3 * s, floor)) << what << " frame " << a.index << " axis " << k;
  }
}

// (a) A seeded shuffle of an occluded sweep, replayed in one run with the clock running on at
// 20 fps (every frame a jump the bounds do not allow): frame by frame what each frame gives
// alone.
TEST(HMarkerIntegrity, ShuffledSweepEqualsNoHistory) {
  const auto seq =
      test::make_sequence(Condition::kOccluded, 48, 1801, scenes().target, scenes().camera.model);
  const FrameSet set = render_set(seq);
  HMarkerEstimator alone(scenes().camera, scenes().target);
  const auto ref = test::run_order(alone, set, in_order(set.frames.size()), {}, true);
  const auto order = test::shuffled(set.frames.size(), 18);
  HMarkerEstimator est(scenes().camera, scenes().target);
  const auto shuf = test::run_order(est, set, order, set.t_ns, false);
  int ok = 0, dropped = 0;
  for (const FrameResult& r : shuf) {
    expect_same(r, ref[r.index], "shuffled");
    ok += r.m.ok();
    dropped += (r.m.flags & kFlagHistoryDropped) != 0;
    if (r.m.ok()) {
      expect_true_pose(r, "shuffled");
    }
  }
  EXPECT_GE(ok, 46);
  EXPECT_GE(dropped, 40);  // nearly every jump is seen for what it is
  // In order, the same frames use the history (it is valid and agrees), with the same results.
  HMarkerEstimator seq_est(scenes().camera, scenes().target);
  const auto in_seq = test::run_order(seq_est, set, in_order(set.frames.size()), {}, false);
  int used = 0;
  for (const FrameResult& r : in_seq) {
    expect_same(r, ref[r.index], "in order");
    used += r.m.ok() && (r.m.flags & kFlagHistoryDropped) == 0 &&
            (r.m.flags & kFlagYawFromContinuity) != 0;
  }
  // 48 frames fly the whole sweep (up to ~2.7 m/s and 150 °/s, near the bounds): about half.
  EXPECT_GE(used, 20);
}

// A fast flight (about 1 m/s and 115 °/s) seen in runs of 1–6 frames at 30 fps with 1–10 s gaps.
render::RenderRequest fast_request(double t, std::uint64_t seed) {
  render::RenderRequest r;
  const double h = 1.8 - 0.7 * std::sin(0.9 * t);
  const double roll = deg_to_rad(12) * std::sin(1.3 * t);
  const double pitch = deg_to_rad(12) * std::sin(1.1 * t + 1);
  const double yaw = 2.0 * t + 0.5 * std::sin(t);
  r.target_from_body.R = rotation_from_euler({roll, pitch, yaw});
  r.target_from_body.p =
      r.target_from_body.R * Vec3(0.04 * h * std::sin(1.7 * t), 0.04 * h * std::cos(1.3 * t), -h);
  r.seed = seed;
  r.scene_seed = seed / 7;
  r.supersample = 2;
  r.h.clutter_count = 8;
  return r;
}

TEST(HMarkerIntegrity, RunsWithLongGapsAreFirstFrames) {
  std::mt19937_64 rng(1802);
  std::uniform_real_distribution<double> gap(1.0, 10.0);
  std::uniform_int_distribution<int> run_len(1, 6);
  FrameSet set;
  set.width = 752;
  set.height = 480;
  std::vector<int> run_of;
  double t = 0.3;
  for (int run = 0; set.frames.size() < 36; ++run) {
    const int n = run_len(rng);
    for (int k = 0; k < n; ++k) {
      const auto req = fast_request(t, 5000 + set.frames.size());
      set.frames.push_back(scenes().renderer[0]->render(req));
      set.t_ns.push_back(static_cast<std::int64_t>(std::llround(t * 1e9)));
      set.truth.push_back(req.target_from_body);
      run_of.push_back(run);
      t += 1.0 / 30;
    }
    t += gap(rng);
  }
  HMarkerEstimator alone(scenes().camera, scenes().target);
  const auto ref = test::run_order(alone, set, in_order(set.frames.size()), {}, true);
  HMarkerEstimator est(scenes().camera, scenes().target);
  const auto res = test::run_order(est, set, in_order(set.frames.size()), {}, false);
  int ok = 0;
  for (std::size_t i = 0; i < res.size(); ++i) {
    expect_same(res[i], ref[i], "gaps");
    if (res[i].m.ok()) {
      ++ok;
      expect_true_pose(res[i], "gaps");
    }
    const bool first_of_run = i == 0 || run_of[i] != run_of[i - 1];
    if (i > 0 && first_of_run) {
      EXPECT_TRUE(res[i].m.flags & kFlagHistoryDropped) << "first frame of a run, " << i;
      EXPECT_FALSE(res[i].m.flags & kFlagYawFromContinuity) << i;
    }
    if (!first_of_run && res[i].m.ok() && res[i - 1].m.ok()) {
      // Within a run the half turn follows continuity: no label jump between 33 ms frames.
      EXPECT_EQ(res[i].e.twin, res[i - 1].e.twin) << i;
      EXPECT_FALSE(res[i].m.flags & kFlagHistoryDropped) << i;
    }
  }
  EXPECT_GE(ok, static_cast<int>(res.size()) - 1);
}

// (d) The last frame 20 cm and 15° away from this one, 33 ms earlier (the bounds allow 10 cm
// and 6.7°): this frame's own evidence wins — its no-history pose, or `lost`; never a pose that
// follows the wrong prior.
TEST(HMarkerIntegrity, PlausibleButWrongHistoryGivesTheTruePoseOrLost) {
  const auto seq =
      test::make_sequence(Condition::kOccluded, 24, 1804, scenes().target, scenes().camera.model);
  std::mt19937_64 rng(1804);
  std::normal_distribution<double> n01(0.0, 1.0);
  int ok = 0, dropped = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const test::Frame& b = seq[i];
    test::Frame a = b;
    Vec3 axis(n01(rng), n01(rng), n01(rng));
    axis.normalize();
    const Mat3 dR = Eigen::AngleAxisd(deg_to_rad(15), axis).toRotationMatrix();
    const double dir = 2 * kPi * (n01(rng) * 0.3 + double(i) / double(seq.size()));
    a.request.target_from_body.R = b.request.target_from_body.R * dR;
    a.request.target_from_body.p += 0.20 * Vec3(std::cos(dir), std::sin(dir), 0);
    a.request.seed += 77;
    const auto img_a = scenes().render(a);
    const auto img_b = scenes().render(b);
    HMarkerEstimator est(scenes().camera, scenes().target);
    HMarkerEstimator alone(scenes().camera, scenes().target);
    const std::int64_t t0 = 1'000'000'000;
    const auto ma = est.process(make_view(img_a, PixelFormat::kGrey, 752, 480), 0, t0);
    FrameResult r, ref;
    r.index = ref.index = i;
    r.m = est.process(make_view(img_b, PixelFormat::kGrey, 752, 480), 1, t0 + 33'333'333);
    ref.m = alone.process(make_view(img_b, PixelFormat::kGrey, 752, 480), 1, t0 + 33'333'333);
    if (r.m.ok()) {
      r.e = test::pose_error(r.m.target_from_body, b.request.target_from_body);
      expect_true_pose(r, "wrong history");
      ++ok;
    }
    if (ref.m.ok()) {
      ref.e = test::pose_error(ref.m.target_from_body, b.request.target_from_body);
    }
    expect_same(r, ref, "wrong history");
    dropped += ma.ok() && (r.m.flags & kFlagHistoryDropped) != 0;
  }
  EXPECT_GE(ok, 22);
  EXPECT_GE(dropped, 18);
}

// A half turn of the output (here the IMU's heading points at the other branch) is a change of
// frame: x and y change sign, roll and pitch stay, so the covariances of x and y with z and the
// angles change sign with them. A filter that uses the correlation of position and tilt (a
// small H's lateral position moves with its tilt) reads these; left unchanged they said the
// opposite of the truth on every flipped frame.
TEST(HMarkerIntegrity, HalfTurnTransformsTheCovariance) {
  const auto seq =
      test::make_sequence(Condition::kClean, 6, 4242, scenes().target, scenes().camera.model);
  int checked = 0;
  double strongest = 0.0;
  for (const test::Frame& f : seq) {
    const auto img = scenes().render(f);
    const ImageView view = make_view(img, PixelFormat::kGrey, 752, 480);
    const EulerZyx truth = euler_from_rotation(f.request.target_from_body.R);
    EulerZyx other = truth;
    other.yaw_rad = wrap_pi(truth.yaw_rad + kPi);
    const std::int64_t t = 1'000'000'000;
    HMarkerSettings anchored;
    anchored.deck_yaw_rad = 0.0;  // the IMU's heading anchors the branch (a known deck heading)
    HMarkerEstimator a(scenes().camera, scenes().target, anchored);
    HMarkerEstimator b(scenes().camera, scenes().target, anchored);
    a.set_attitude_hint(truth, t);
    b.set_attitude_hint(other, t);
    const VisionMeasurement ma = a.process(view, 0, t);
    const VisionMeasurement mb = b.process(view, 0, t);
    if (!ma.ok() || !mb.ok()) {
      continue;
    }
    ++checked;
    const Vec3 pa = ma.target_from_body.p, pb = mb.target_from_body.p;
    EXPECT_NEAR(pb.x(), -pa.x(), 1e-9);
    EXPECT_NEAR(pb.y(), -pa.y(), 1e-9);
    EXPECT_NEAR(pb.z(), pa.z(), 1e-9);
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        const double sign = ((i < 2) != (j < 2)) ? -1.0 : 1.0;
        const double want = sign * ma.covariance(i, j);
        EXPECT_NEAR(mb.covariance(i, j), want, 1e-9 * std::abs(want) + 1e-18)
            << "frame " << f.request.seed << " (" << i << ", " << j << ")";
      }
    }
    strongest = std::max(strongest, std::abs(ma.covariance(0, 4)) /
                                        std::sqrt(ma.covariance(0, 0) * ma.covariance(4, 4)));
  }
  EXPECT_GE(checked, 5);
  EXPECT_GT(strongest, 0.3) << "the x–pitch correlation the test is about";
}

// The prior's validity follows the motion bounds: the same 20 cm / 15° jump is a valid motion
// over 1 s at 3 m/s and 200 °/s for the tracking region, but not for the half turn.
TEST(HMarkerIntegrity, ValidityFollowsTheMotionBounds) {
  const CameraModel& cam = scenes().camera.model;
  const HModel model = HModel::from_target(scenes().target);
  PlanarPose prior;
  prior.t_CT = Vec3(0.05, -0.02, 1.8);
  MotionBounds b;
  const auto v30 = history_validity(cam, model, b, prior, 1.0 / 30, 1.0);
  EXPECT_TRUE(v30.have);
  EXPECT_FALSE(v30.track);  // 3 m/s and 200 °/s: the region would be most of the frame
  EXPECT_FALSE(v30.fit);    // 10 cm and 6.7° move the H by far more than the fit's capture
  EXPECT_TRUE(v30.yaw);
  const auto v05 = history_validity(cam, model, b, prior, 0.5, 1.0);
  EXPECT_FALSE(v05.yaw);  // 100° possible: a half turn cannot be told
  EXPECT_FALSE(v05.track);
  MotionBounds slow;
  slow.max_speed_m_s = 0.3;
  slow.max_angular_rate_rad_s = deg_to_rad(30);
  const auto vs = history_validity(cam, model, slow, prior, 0.1, 1.0);
  EXPECT_TRUE(vs.track);  // slower bounds: 0.1 s keep the region and the yaw
  EXPECT_TRUE(vs.yaw);
  EXPECT_TRUE(history_validity(cam, model, slow, prior, 1.0 / 30, 1.0).track);
  EXPECT_FALSE(history_validity(cam, model, b, prior, 0.2, 1.0).track);
  EXPECT_LT(history_validity(cam, model, slow, prior, 1.0 / 30, 1.0).displacement_px,
            0.5 * v30.displacement_px);
  EXPECT_FALSE(history_validity(cam, model, b, prior, 1.5, 1.0).have);   // past yaw_continuity_s
  EXPECT_FALSE(history_validity(cam, model, b, prior, -0.1, 1.0).have);  // time ran backwards
  // Consistency: a pose the bounds reach, and one they do not.
  PlanarPose near = prior, far = prior;
  near.t_CT += Vec3(0.03, 0, 0);
  far.t_CT += Vec3(0.20, 0, 0);
  far.R_CT = Eigen::AngleAxisd(deg_to_rad(15), Vec3::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(consistent_with_prior(prior, near, v30));
  EXPECT_FALSE(consistent_with_prior(prior, far, v30));
  // The two poses' own noise widens the test by 3 combined σ, no more: a small marker's tilt,
  // known to 3°, may differ by 9° between two frames 33 ms apart; a frame-scale H's may not.
  PlanarPose tilted = prior;
  tilted.R_CT = Eigen::AngleAxisd(deg_to_rad(9), Vec3::UnitX()).toRotationMatrix();
  const PoseNoise small{deg_to_rad(3), 0.002}, sharp{deg_to_rad(0.05), 0.0005};
  EXPECT_FALSE(consistent_with_prior(prior, tilted, v30, sharp, sharp));
  EXPECT_TRUE(consistent_with_prior(prior, tilted, v30, small, small));
  // ... by no more: 6.7° of motion and 3 × 4.2° of noise reach 15° (far), not 30°.
  PlanarPose turned = prior;
  turned.R_CT = Eigen::AngleAxisd(deg_to_rad(30), Vec3::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(consistent_with_prior(prior, far, v30, small, small));
  EXPECT_FALSE(consistent_with_prior(prior, turned, v30, small, small));
  // The target's shift in C: 10 cm + 1 cm, and 1.8 m × 7.7° of rotation about the camera: 35 cm.
  PlanarPose shifted = prior;
  shifted.t_CT += Vec3(0.40, 0, 0);
  EXPECT_FALSE(consistent_with_prior(prior, shifted, v30, small, small));
  const PoseNoise loose{deg_to_rad(3), 0.03};
  EXPECT_TRUE(consistent_with_prior(prior, shifted, v30, loose, loose));
}

// Nothing allocated per frame on the integrity paths: history dropped, reprocessed, cross-check.
TEST(HMarkerIntegrity, NoAllocationWithShuffledHistory) {
  const auto seq =
      test::make_sequence(Condition::kOccluded, 8, 1805, scenes().target, scenes().camera.model);
  const FrameSet set = render_set(seq);
  HMarkerEstimator est(scenes().camera, scenes().target);
  test::run_order(est, set, in_order(set.frames.size()), {}, false);  // warm-up
  const auto order = test::shuffled(set.frames.size(), 3);
  AllocationScope scope;
  int ok = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    ok += est.process(make_view(set.frames[order[k]], PixelFormat::kGrey, 752, 480), k,
                      static_cast<std::int64_t>(k + 100) * 33'000'000)
              .ok();
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(ok, 7);
}

}  // namespace
}  // namespace deckhand::hmarker
