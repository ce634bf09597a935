// The ring cue (ring_cue.h) and its use by HMarkerEstimator: the robust ellipse fit, the circle's
// two poses from its conic and the choice between them, ring-only fixes on rendered H-1 frames
// with 40–80 % of the H hidden (condition heavy-occlusion), no detections on marker-free decks,
// no allocation per frame, the settings keys.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>

#include "config/toml_reader.h"
#include "core/alloc_counter.h"
#include "evaluate.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/hmarker/ring_cue.h"

namespace deckhand::hmarker {
namespace {

using test::Condition;
using test::Scenes;

Scenes& scenes() {
  static Scenes s(DECKHAND_SOURCE_DIR);
  return s;
}

ImageView grey(const std::vector<std::uint8_t>& img) {
  return make_view(img, PixelFormat::kGrey, 752, 480);
}

// ---------------------------------------------------------------- ellipse fit

struct EllipseGeom {
  Vec2 c = Vec2::Zero();
  double a = 0, b = 0, th = 0;  // semi-axes (a ≥ b) and the major axis' angle
};

Vec2 ellipse_point(const EllipseGeom& e, double t) {
  const Vec2 q(e.a * std::cos(t), e.b * std::sin(t));
  return e.c + Vec2(std::cos(e.th) * q.x() - std::sin(e.th) * q.y(),
                    std::sin(e.th) * q.x() + std::cos(e.th) * q.y());
}

EllipseGeom geometry(const ConicCoeffs& k) {
  Mat3 Q = conic_matrix(k);
  if (Q.topLeftCorner<2, 2>().trace() < 0) {
    Q = -Q;  // the same conic; A positive definite for an ellipse
  }
  const Eigen::Matrix2d A = Q.topLeftCorner<2, 2>();
  const Vec2 b = Q.topRightCorner<2, 1>();
  EllipseGeom g;
  g.c = -A.inverse() * b;
  const double F = Q(2, 2) + b.dot(g.c);  // conic's value at the centre
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(A);
  g.a = std::sqrt(-F / es.eigenvalues()(0));
  g.b = std::sqrt(-F / es.eigenvalues()(1));
  g.th = std::atan2(es.eigenvectors()(1, 0), es.eigenvectors()(0, 0));
  return g;
}

double axis_angle_diff(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

constexpr double kF = 988.4475;  // cam-pelican fx: normalised units ↔ pixels

TEST(EllipseFit, DirectFitIsExactOnNoiseFreePoints) {
  const EllipseGeom truth{{0.05, -0.03}, 0.2, 0.12, 0.4};
  std::vector<Vec2> pts;
  for (int i = 0; i < 40; ++i) {
    pts.push_back(ellipse_point(truth, 0.3 + 3.5 * i / 39.0));  // a 200° arc
  }
  const auto fit = fit_ellipse_direct(pts);
  ASSERT_TRUE(fit);
  const EllipseGeom g = geometry(*fit);
  EXPECT_NEAR(g.c.x(), truth.c.x(), 1e-10);
  EXPECT_NEAR(g.c.y(), truth.c.y(), 1e-10);
  EXPECT_NEAR(g.a, truth.a, 1e-10);
  EXPECT_NEAR(g.b, truth.b, 1e-10);
  EXPECT_LT(axis_angle_diff(g.th, truth.th), 1e-9);
  // Degenerate input: too few points, collinear points.
  EXPECT_FALSE(fit_ellipse_direct(std::span<const Vec2>(pts.data(), 4)));
  std::vector<Vec2> line;
  for (int i = 0; i < 10; ++i) {
    line.emplace_back(0.01 * i, 0.02 * i);
  }
  EXPECT_FALSE(fit_ellipse_direct(line));
}

TEST(EllipseFit, RansacRecoversAKnownConicFromNoisyPointsWithOutliers) {
  // 300 points in angular order on a 250° arc, 0.5 px noise, 30 % of them replaced by outliers
  // anywhere around the ellipse (normalised units, 1 px = 1/fx).
  const EllipseGeom truth{{-0.02, 0.04}, 0.25, 0.17, -0.7};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5 / kF);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Vec2> pts;
  std::vector<bool> outlier;
  for (int i = 0; i < 300; ++i) {
    const bool out = i % 10 < 3;
    const Vec2 p = ellipse_point(truth, 1.0 + 4.36 * i / 299.0);
    pts.push_back(out ? Vec2(truth.c + Vec2(u(rng), u(rng)))
                      : Vec2(p + Vec2(noise(rng), noise(rng))));
    outlier.push_back(out);
  }
  std::vector<double> inl(pts.size());
  const auto fit = fit_ellipse_ransac(pts, 1.5 / kF, 128, 42, 24, inl);
  ASSERT_TRUE(fit);
  const EllipseGeom g = geometry(*fit);
  EXPECT_LT((g.c - truth.c).norm() * kF, 0.3);
  EXPECT_LT(std::abs(g.a - truth.a) * kF, 0.3);
  EXPECT_LT(std::abs(g.b - truth.b) * kF, 0.3);
  EXPECT_LT(rad_to_deg(axis_angle_diff(g.th, truth.th)), 0.3);
  int true_kept = 0, far_kept = 0, n_true = 0;
  const Mat3 Qt = conic_matrix(*fit_ellipse_direct(std::vector<Vec2>{
      ellipse_point(truth, 0), ellipse_point(truth, 1), ellipse_point(truth, 2),
      ellipse_point(truth, 3), ellipse_point(truth, 4), ellipse_point(truth, 5)}));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!outlier[i]) {
      ++n_true;
      true_kept += inl[i] > 0;
    } else if (sampson_distance(Qt, pts[i]) * kF > 3) {
      far_kept += inl[i] > 0;
    }
  }
  EXPECT_GE(true_kept, 0.95 * n_true);
  EXPECT_EQ(far_kept, 0);
  // Deterministic: the same seed gives the same conic.
  std::vector<double> inl2(pts.size());
  const auto again = fit_ellipse_ransac(pts, 1.5 / kF, 128, 42, 24, inl2);
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, *fit);
}

// ---------------------------------------------------------------- circle pose

// The image (normalised coordinates) of the circle of radius r in the plane z_T = 0 under C ← T:
// x ∝ H (X, Y, 1) with H = [r1 r2 t], and the circle is (X, Y, 1) diag(1, 1, −r²) (X, Y, 1)ᵀ = 0.
Mat3 projected_circle(const PlanarPose& p, double r) {
  Mat3 H;
  H.col(0) = p.R_CT.col(0);
  H.col(1) = p.R_CT.col(1);
  H.col(2) = p.t_CT;
  const Mat3 Hi = H.inverse();
  return Hi.transpose() * Vec3(1, 1, -r * r).asDiagonal() * Hi;
}

PlanarPose camera_pose(double roll_deg, double pitch_deg, double yaw_deg, const Vec3& t) {
  PlanarPose p;
  p.R_CT = rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)});
  p.t_CT = t;
  return p;
}

TEST(CirclePose, BothSolutionsFromAProjectedCircleOneIsTheTruth) {
  const double r = 0.30;
  for (const PlanarPose& truth :
       {camera_pose(12, -8, 30, {0.10, -0.05, 1.8}), camera_pose(-15, 4, -120, {-0.2, 0.1, 1.1}),
        camera_pose(3, 14, 75, {0.0, 0.3, 2.6}), camera_pose(0.5, -0.3, 10, {0.02, 0.01, 1.5})}) {
    const auto sols = circle_poses_from_conic(projected_circle(truth, r), r);
    ASSERT_TRUE(sols);
    const Vec3 n = truth.R_CT.col(2);
    const double e0 = ((*sols)[0].centre - truth.t_CT).norm() + ((*sols)[0].normal - n).norm();
    const double e1 = ((*sols)[1].centre - truth.t_CT).norm() + ((*sols)[1].normal - n).norm();
    EXPECT_LT(std::min(e0, e1), 1e-9);
    // The other solution sees the same ellipse (its circle projects to the same conic).
    const CirclePose& other = (*sols)[e0 < e1 ? 1 : 0];
    EXPECT_GT(other.normal.dot(other.centre), 0);  // plane in front, normal away from the camera
    EXPECT_NEAR(other.normal.norm(), 1, 1e-12);
    // Through the direct fit of projected points: the same to fit precision.
    std::vector<Vec2> pts;
    for (int i = 0; i < 60; ++i) {
      const double a = 2 * kPi * i / 60;
      const Vec3 P = truth.R_CT * Vec3(r * std::cos(a), r * std::sin(a), 0) + truth.t_CT;
      pts.emplace_back(P.x() / P.z(), P.y() / P.z());
    }
    const auto fit = fit_ellipse_direct(pts);
    ASSERT_TRUE(fit);
    const auto sols2 = circle_poses_from_conic(conic_matrix(*fit), r);
    ASSERT_TRUE(sols2);
    const double f0 = ((*sols2)[0].centre - truth.t_CT).norm() + ((*sols2)[0].normal - n).norm();
    const double f1 = ((*sols2)[1].centre - truth.t_CT).norm() + ((*sols2)[1].normal - n).norm();
    EXPECT_LT(std::min(f0, f1), 1e-7);
  }
}

TEST(CirclePose, ThePriorNormalChoosesAndGravityBreaksTies) {
  const double r = 0.30;
  const PlanarPose truth = camera_pose(12, -8, 30, {0.10, -0.05, 1.8});
  const auto sols = circle_poses_from_conic(projected_circle(truth, r), r);
  ASSERT_TRUE(sols);
  const Vec3 n = truth.R_CT.col(2);
  const int true_idx = ((*sols)[0].normal - n).norm() < ((*sols)[1].normal - n).norm() ? 0 : 1;
  const Vec3 n_other = (*sols)[1 - true_idx].normal;
  ASSERT_GT(std::acos(n.dot(n_other)), deg_to_rad(5));  // a tilted view: two distinct poses
  // A prior 3° off the truth (last frame's normal) picks the truth.
  const Vec3 prior = Eigen::AngleAxisd(deg_to_rad(3), Vec3::UnitX()) * n;
  RingChoice ch{};
  EXPECT_EQ(choose_circle(*sols, prior, nullptr, deg_to_rad(2), &ch), true_idx);
  EXPECT_EQ(ch, RingChoice::kContinuity);
  // It is the prior that decides: next to the other solution, it picks that one.
  EXPECT_EQ(choose_circle(*sols, n_other, nullptr, deg_to_rad(2), &ch), 1 - true_idx);
  // A prior equally far from both: gravity (here the true deck normal) decides.
  const Vec3 mid = (n + n_other).normalized();
  EXPECT_EQ(choose_circle(*sols, mid, &n, deg_to_rad(2), &ch), true_idx);
  EXPECT_EQ(ch, RingChoice::kGravity);
}

// ---------------------------------------------------------------- rendered H-1 frames

constexpr std::int64_t kFrameNs = 50'000'000;  // 20 fps

struct HeavyRun {
  std::vector<test::Frame> seq;
  std::vector<std::vector<std::uint8_t>> img;
  double occ_min = 1, occ_max = 0;
  int occluded_frames = 0;
  int ok_ring = 0, ok_h = 0;          // on occluded frames, ring cue on
  int ok_no_ring = 0;                 // on occluded frames, ring cue off
  test::AccuracyStats ring_only;      // ring-only fixes
  test::AccuracyStats h_on_occluded;  // H fixes on occluded frames
  test::AccuracyStats ring_only_imu;  // ring-only fixes with an IMU yaw hint
  double centre_se = 0;               // Σ |t_CT error|² over the ring-only fixes (yaw-free)
  double ring_ns = 0;                 // Σ ring-cue time over them
  std::vector<VisionMeasurement> m;
  std::vector<double> h_age_s;     // age of the last H fix at each frame (−1: none)
  std::vector<double> yaw_rate;    // rate between the last two H fixes (0 when > 0.25 s apart)
  std::vector<double> last_h_yaw;  // its output yaw
  std::vector<double> last_h_yaw_var;
  HMarkerStats stats;
};

constexpr int kHeavyFrames = 150;

// The heavy-occlusion flight turns at most ~40 °/s: bounds that say so (issue 18). With the
// default 200 °/s a yaw carried blind is valid for 0.4 s only (RingCueYawValidity below).
HMarkerSettings slow_flight() {
  HMarkerSettings s;
  s.motion.max_speed_m_s = 1.0;
  s.motion.max_angular_rate_rad_s = deg_to_rad(60);
  return s;
}

const HeavyRun& heavy_run() {
  static const HeavyRun run = [] {
    HeavyRun r;
    r.seq = test::make_sequence(Condition::kHeavyOcclusion, kHeavyFrames, 201, scenes().target,
                                scenes().camera.model);
    HMarkerEstimator est(scenes().camera, scenes().target, slow_flight());
    HMarkerSettings off = slow_flight();
    off.ring_cue = false;
    HMarkerEstimator est_off(scenes().camera, scenes().target, off);
    HMarkerEstimator est_imu(scenes().camera, scenes().target, slow_flight());
    double last_h_t = -1, yaw = 0, yaw_var = 0, rate = 0;
    for (int i = 0; i < kHeavyFrames; ++i) {
      const auto& f = r.seq[static_cast<std::size_t>(i)];
      render::RenderStats rs;
      r.img.push_back(scenes().render(f, &rs));
      const bool occluded = i % test::kHeavyBlock >= test::kHeavyClean;
      if (occluded) {
        r.occ_min = std::min(r.occ_min, rs.h_occluded_fraction);
        r.occ_max = std::max(r.occ_max, rs.h_occluded_fraction);
      }
      const std::int64_t t = i * kFrameNs;
      const VisionMeasurement m = est.process(grey(r.img.back()), static_cast<std::uint64_t>(i), t);
      const VisionMeasurement m_off =
          est_off.process(grey(r.img.back()), static_cast<std::uint64_t>(i), t);
      // An IMU whose heading is the truth's plus an offset (the deck heading is not configured,
      // so only its yaw changes are used); the body is level in the world in these scenarios.
      const double yaw_true = euler_from_rotation(f.request.target_from_body.R).yaw_rad;
      est_imu.set_attitude_hint({0.0, 0.0, wrap_pi(yaw_true + 0.7)}, t);
      const VisionMeasurement m_imu =
          est_imu.process(grey(r.img.back()), static_cast<std::uint64_t>(i), t);
      if (m_imu.ok() && (m_imu.flags & kFlagRingOnly)) {
        r.ring_only_imu.add(m_imu, f.request.target_from_body);
      }
      r.h_age_s.push_back(last_h_t < 0 ? -1 : (static_cast<double>(t) * 1e-9 - last_h_t));
      r.last_h_yaw.push_back(yaw);
      r.yaw_rate.push_back(rate);
      r.last_h_yaw_var.push_back(yaw_var);
      const bool ring = m.ok() && (m.flags & kFlagRingOnly);
      if (m.ok() && !ring) {
        const double now = static_cast<double>(t) * 1e-9;
        const double y = euler_from_rotation(m.target_from_body.R).yaw_rad;
        rate = last_h_t >= 0 && now - last_h_t <= 0.25 + 1e-9 ? wrap_pi(y - yaw) / (now - last_h_t)
                                                              : 0.0;
        last_h_t = now;
        yaw = y;
        yaw_var = m.covariance(5, 5);
      }
      if (occluded) {
        ++r.occluded_frames;
        r.ok_ring += ring;
        r.ok_h += m.ok() && !ring;
        r.ok_no_ring += m_off.ok();
        if (m.ok() && !ring) {
          r.h_on_occluded.add(m, f.request.target_from_body);
        }
      }
      if (ring) {
        r.ring_only.add(m, f.request.target_from_body);
        const CameraMount mount = CameraMount::spec_default();
        const Vec3 t_true = camera_pose_in_target(f.request.target_from_body, mount).inverse().p;
        const Vec3 t_est = camera_pose_in_target(m.target_from_body, mount).inverse().p;
        r.centre_se += (t_est - t_true).squaredNorm();
        r.ring_ns += static_cast<double>(m.stage_ns[6]);
      }
      r.m.push_back(m);
    }
    r.stats = est.stats();
    return r;
  }();
  return run;
}

TEST(RingCue, HeavyOcclusionKeepsReportingRingOnlyPoses) {
  const HeavyRun& r = heavy_run();
  const auto& s = r.ring_only;
  std::printf(
      "heavy occlusion (%d frames, %d occluded, %.0f–%.0f %% of the H hidden):\n"
      "  occluded frames with a pose: %.1f %% (ring-only %d, H %d); ring cue off: %.1f %%\n"
      "  ring-only RMSE: x %.2f cm, y %.2f cm, z %.2f cm, roll %.3f°, pitch %.3f°, yaw %.2f°\n",
      kHeavyFrames, r.occluded_frames, 100 * r.occ_min, 100 * r.occ_max,
      100.0 * (r.ok_ring + r.ok_h) / r.occluded_frames, r.ok_ring, r.ok_h,
      100.0 * r.ok_no_ring / r.occluded_frames, 100 * s.rmse(0), 100 * s.rmse(1), 100 * s.rmse(2),
      rad_to_deg(s.rmse(3)), rad_to_deg(s.rmse(4)), rad_to_deg(s.rmse(5)));
  const auto& si = r.ring_only_imu;
  std::printf(
      "  ring centre in C (yaw-free): RMS %.2f cm; ring cue %.2f ms per fix\n"
      "  with IMU yaw changes (%d ring-only): x %.2f cm, y %.2f cm, z %.2f cm, yaw %.3f°\n",
      100 * std::sqrt(r.centre_se / std::max(s.detected, 1)),
      1e-6 * r.ring_ns / std::max(s.detected, 1), si.detected, 100 * si.rmse(0), 100 * si.rmse(1),
      100 * si.rmse(2), rad_to_deg(si.rmse(5)));
  if (r.h_on_occluded.detected > 0) {
    const auto& h = r.h_on_occluded;
    std::printf(
        "  H fixes on occluded frames RMSE: x %.2f y %.2f z %.2f cm, roll %.3f pitch %.3f °\n",
        100 * h.rmse(0), 100 * h.rmse(1), 100 * h.rmse(2), rad_to_deg(h.rmse(3)),
        rad_to_deg(h.rmse(4)));
  }
  EXPECT_GE(r.occ_min, 0.30);
  EXPECT_EQ(r.stats.ring_only, static_cast<std::uint64_t>(r.ring_only.detected));
  // The cue's purpose: most heavily occluded frames keep a pose; without it most are lost.
  EXPECT_GE(r.ok_ring + r.ok_h, 0.9 * r.occluded_frames);
  EXPECT_LT(r.ok_no_ring, 0.5 * r.occluded_frames);
  // Bounds measured on this sequence (see the printout), with some margin: the ring measures
  // z, roll and pitch well; x/y carry the carried yaw's error swung about the ring's centre.
  EXPECT_LT(s.rmse(2), 1.0 * 0.01);
  EXPECT_LT(rad_to_deg(s.rmse(3)), 0.5);
  EXPECT_LT(rad_to_deg(s.rmse(4)), 0.5);
  EXPECT_LT(std::hypot(s.rmse(0), s.rmse(1)), 5 * 0.01);
  EXPECT_LT(std::sqrt(r.centre_se / std::max(s.detected, 1)), 1.0 * 0.01);
  // With the IMU's yaw changes bridging the gap, x/y come down to the ring's own accuracy.
  EXPECT_GE(si.detected, s.detected / 2);
  EXPECT_LT(std::hypot(si.rmse(0), si.rmse(1)), 1.5 * 0.01);
}

TEST(RingCue, RingOnlyFixesHoldTheYawAndSaySo) {
  const HeavyRun& r = heavy_run();
  int n = 0;
  for (std::size_t i = 0; i < r.m.size(); ++i) {
    const VisionMeasurement& m = r.m[i];
    if (!m.ok() || !(m.flags & kFlagRingOnly)) {
      continue;
    }
    ++n;
    EXPECT_TRUE(m.flags & kFlagPartialTarget);
    EXPECT_TRUE(m.flags & kFlagAttitudeFromVision);
    EXPECT_TRUE(m.flags & kFlagYawFromContinuity);  // no IMU here: the last fix's yaw
    EXPECT_EQ(m.extra[kExPath], 20.0);
    // Only while tracking: a verified H fix at most ring_cue_max_age_s ago.
    ASSERT_GE(r.h_age_s[i], 0.0);
    EXPECT_LE(r.h_age_s[i], 1.0 + 1e-9);
    // Yaw carried from the last H fix at the rate of the last two; its variance grows with age.
    EXPECT_NEAR(wrap_pi(euler_from_rotation(m.target_from_body.R).yaw_rad - r.last_h_yaw[i] -
                        r.yaw_rate[i] * r.h_age_s[i]),
                0, 1e-6);
    // 20 °/s, or a fifth of the bounded rotation (60 °/s / 5) when that is more.
    const double drift = std::max(deg_to_rad(20), deg_to_rad(60) / 5) * r.h_age_s[i];
    EXPECT_NEAR(m.covariance(5, 5), r.last_h_yaw_var[i] + drift * drift, 1e-9);
    for (int k = 0; k < 6; ++k) {
      EXPECT_GT(m.covariance(k, k), 0.0);
    }
  }
  EXPECT_GT(n, 0);
}

TEST(RingCue, MarkerFreeDecksGiveNoDetections) {
  // At acquisition: the marker-free condition (a third of the frames with the ring alone).
  const auto seq =
      test::make_sequence(Condition::kMarkerFree, 60, 204, scenes().target, scenes().camera.model);
  HMarkerEstimator est(scenes().camera, scenes().target);
  int detected = 0;
  for (int i = 0; i < 60; ++i) {
    const auto img = scenes().render(seq[static_cast<std::size_t>(i)]);
    detected += est.process(grey(img), static_cast<std::uint64_t>(i), i * kFrameNs).ok();
  }
  EXPECT_EQ(detected, 0);
  EXPECT_EQ(est.stats().ring_attempts, 0u);  // no H fix: the cue never runs
  // While tracking: an H fix, then the deck without marker and ring (clutter only) under the
  // same pose — the cue runs and must find nothing.
  render::RenderRequest req;
  req.target_from_body.R = rotation_from_euler({deg_to_rad(5), deg_to_rad(-7), deg_to_rad(40)});
  req.target_from_body.p = req.target_from_body.R * Vec3(0.02, -0.01, -1.7);
  req.seed = 11;
  req.supersample = 2;
  HMarkerEstimator est2(scenes().camera, scenes().target, slow_flight());
  ASSERT_TRUE(est2.process(grey(scenes().renderer[0]->render(req)), 0, 0).ok());
  int false_ring = 0;
  for (int i = 1; i <= 12; ++i) {
    render::RenderRequest q = req;
    q.seed = 100 + static_cast<std::uint64_t>(i);
    q.scene_seed = 7 + static_cast<std::uint64_t>(i / 4);
    q.h.draw_marker = false;
    q.h.draw_ring = false;
    q.h.clutter_count = 16;
    false_ring += est2.process(grey(scenes().renderer[0]->render(q)), static_cast<std::uint64_t>(i),
                               i * kFrameNs)
                      .ok();
  }
  EXPECT_EQ(false_ring, 0);
  EXPECT_GE(est2.stats().ring_attempts, 12u);
}

TEST(RingCue, NoAllocationPerFrame) {
  const HeavyRun& r = heavy_run();
  HMarkerEstimator est(scenes().camera, scenes().target);
  // Warm-up over the first block (clean, then occluded: both paths run once).
  for (int i = 0; i < test::kHeavyBlock; ++i) {
    est.process(grey(r.img[static_cast<std::size_t>(i)]), static_cast<std::uint64_t>(i),
                i * kFrameNs);
  }
  est.reset();
  const std::uint64_t ring0 = est.stats().ring_only;
  AllocationScope scope;
  for (int i = test::kHeavyBlock; i < 2 * test::kHeavyBlock; ++i) {
    est.set_attitude_hint({0.0, 0.0, 0.1}, i * kFrameNs);
    est.process(grey(r.img[static_cast<std::size_t>(i)]), static_cast<std::uint64_t>(i),
                i * kFrameNs);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(est.stats().ring_only, ring0);
}

TEST(RingCue, TargetsWithoutARingAndTheSwitchNeverUseIt) {
  const HeavyRun& r = heavy_run();
  HMarkerTarget no_ring = scenes().target;
  no_ring.ring_outer_radius_m = 0;
  no_ring.ring_width_m = 0;
  HMarkerEstimator a(scenes().camera, no_ring);
  EXPECT_EQ(a.last_ring(), nullptr);
  HMarkerSettings off;
  off.ring_cue = false;
  HMarkerEstimator b(scenes().camera, scenes().target, off);
  EXPECT_EQ(b.last_ring(), nullptr);
  HMarkerSettings corners;  // the baseline stays plain
  corners.mode = HMarkerMode::kCorners;
  HMarkerEstimator c(scenes().camera, scenes().target, corners);
  EXPECT_EQ(c.last_ring(), nullptr);
  for (int i = 0; i < test::kHeavyBlock; ++i) {
    const auto v = grey(r.img[static_cast<std::size_t>(i)]);
    EXPECT_FALSE(a.process(v, static_cast<std::uint64_t>(i), i * kFrameNs).flags & kFlagRingOnly);
    EXPECT_FALSE(b.process(v, static_cast<std::uint64_t>(i), i * kFrameNs).flags & kFlagRingOnly);
    EXPECT_FALSE(c.process(v, static_cast<std::uint64_t>(i), i * kFrameNs).flags & kFlagRingOnly);
  }
  EXPECT_EQ(c.stats().ring_attempts, 0u);
  EXPECT_EQ(a.stats().ring_attempts, 0u);
  EXPECT_EQ(b.stats().ring_attempts, 0u);
}

TEST(RingCue, SettingsKeys) {
  TomlDocument doc = TomlDocument::parse(
      "[hmarker]\nring_cue = false\nring_cue_max_age_s = 0.5\nring_cue_yaw_drift_deg_s = 5\n"
      "ring_min_coverage = 0.4\nring_min_span_deg = 200\nring_max_rms_px = 0.6\n"
      "ring_min_gradient = 8\nring_search_fraction = 0.2\n",
      "test.toml");
  TableReader root = doc.root();
  TableReader t = root.table("hmarker");
  const HMarkerSettings s = read_hmarker_settings(t);
  EXPECT_FALSE(s.ring_cue);
  EXPECT_DOUBLE_EQ(s.ring_cue_max_age_s, 0.5);
  EXPECT_DOUBLE_EQ(s.ring_cue_yaw_drift_rad_s, deg_to_rad(5.0));
  EXPECT_DOUBLE_EQ(s.ring.min_coverage, 0.4);
  EXPECT_DOUBLE_EQ(s.ring.min_span_rad, deg_to_rad(200.0));
  EXPECT_DOUBLE_EQ(s.ring.max_rms_px, 0.6);
  EXPECT_DOUBLE_EQ(s.ring.min_gradient, 8.0);
  EXPECT_DOUBLE_EQ(s.ring.search_fraction, 0.2);
  const HMarkerSettings d{};
  EXPECT_TRUE(d.ring_cue);
  EXPECT_DOUBLE_EQ(d.ring_cue_max_age_s, 1.0);
}

}  // namespace
}  // namespace deckhand::hmarker

namespace deckhand::hmarker {
namespace {

// Issue 18: the carried yaw is a prior valid while the bounded rotation since the last H fix
// stays under 80°: at the default 200 °/s no ring-only fix is older than 0.4 s.
TEST(RingCue, RingCueYawValidity) {
  const HeavyRun& r = heavy_run();
  HMarkerEstimator est(scenes().camera, scenes().target);  // default bounds
  double last_h = -1;
  int ring = 0;
  for (int i = 0; i < kHeavyFrames; ++i) {
    const double t = i * 0.05;
    const VisionMeasurement m = est.process(grey(r.img[static_cast<std::size_t>(i)]),
                                            static_cast<std::uint64_t>(i), i * kFrameNs);
    if (m.ok() && !(m.flags & kFlagRingOnly)) {
      last_h = t;
    } else if (m.ok()) {
      ++ring;
      EXPECT_LE(t - last_h, (80.0 - 1.0) / 200.0 + 1e-9) << i;
    }
  }
  EXPECT_GT(ring, 0);
}

}  // namespace
}  // namespace deckhand::hmarker
