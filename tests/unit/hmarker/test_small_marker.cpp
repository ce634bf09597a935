// The small-marker search (small_marker.h) on renders with ground truth: the printed helipad of
// the real-photo set (config/targets/helipad-yolo-octagon.toml, an H 5 cm long) under its own
// calibrated Raspberry Pi camera at 1.1–1.9 m, where the H spans 15–27 px with 3–5 px strokes —
// the size of the H in the real photographs (test_realdata.cpp), here with a truth to compare.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "config/toml_reader.h"
#include "core/alloc_counter.h"
#include "evaluate.h"
#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_detector.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/hmarker/hmarker_settings.h"

namespace deckhand::hmarker {
namespace {

const std::string kSrc = DECKHAND_SOURCE_DIR;

struct Fixture {
  CameraFile camera = load_camera_file(kSrc + "/config/cameras/helipad-yolo-picam.toml");
  TargetFile target_file = load_target_file(kSrc + "/config/targets/helipad-yolo-octagon.toml");
  HMarkerTarget target = std::get<HMarkerTarget>(target_file.target);
  render::Renderer renderer{camera, target_file};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// A smooth handheld-like sequence: distance 1.1–1.9 m, tilt up to ±10°, yaw through 200°,
// the H kept within the central 60 % of the frame.
std::vector<render::RenderRequest> sequence(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ph(0, 2 * kPi);
  const double p1 = ph(rng), p2 = ph(rng), p3 = ph(rng), p4 = ph(rng);
  std::vector<render::RenderRequest> out;
  for (int i = 0; i < n; ++i) {
    const double s = double(i) / n;
    const double h = 1.5 + 0.4 * std::sin(2 * kPi * s + p1);
    render::RenderRequest r;
    r.target_from_body.R = rotation_from_euler({deg_to_rad(10) * std::sin(4 * kPi * s + p2),
                                                deg_to_rad(10) * std::sin(3 * kPi * s + p3),
                                                deg_to_rad(-100 + 200 * s)});
    const double x = 0.25 * h * std::sin(2 * kPi * s + p4), y = 0.18 * h * std::cos(3 * kPi * s);
    r.target_from_body.p = r.target_from_body.R * Vec3(x, y, -h);
    r.seed = seed * 1000 + static_cast<std::uint64_t>(i);
    r.scene_seed = seed;
    r.h.paint_dn = 200;
    r.h.deck_dn = 55;
    r.h.clutter_count = 6;
    out.push_back(r);
  }
  return out;
}

ImageView grey(const std::vector<std::uint8_t>& img) {
  const CameraModel& c = fixture().camera.model;
  return make_view(img, PixelFormat::kGrey, c.width(), c.height());
}

double h_length_px(const render::RenderStats& st) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const Vec2& v : st.h_corner_px) {
    x0 = std::min(x0, v.x());
    x1 = std::max(x1, v.x());
    y0 = std::min(y0, v.y());
    y1 = std::max(y1, v.y());
  }
  return std::max(x1 - x0, y1 - y0);
}

TEST(SmallMarker, FindsA20PixelHThatTheFrameScaleSearchMisses) {
  Fixture& f = fixture();
  const HModel model = HModel::from_target(f.target);
  DetectorParams with;
  DetectorParams without;
  without.small.enabled = false;
  HMarkerDetector det_with(f.camera.model, model, with);
  HMarkerDetector det_without(f.camera.model, model, without);
  test::AccuracyStats stats;
  int found_without = 0, n = 0;
  double across_sq = 0, range_sq = 0;
  double min_len = 1e9, max_len = 0;
  for (const auto& req : sequence(40, 7)) {
    render::RenderStats st;
    const auto img = f.renderer.render(req, &st);
    min_len = std::min(min_len, h_length_px(st));
    max_len = std::max(max_len, h_length_px(st));
    ++n;
    found_without += det_without.detect(grey(img), {}).found;
    // Gravity as the IMU gives it (the estimator's set_attitude_hint): z_T seen in C.
    DetectPrior prior;
    const Mat3 R_TC = req.target_from_body.R * req.mount.body_from_camera.R;
    prior.expected_z_T_in_C = Vec3(R_TC.transpose() * Vec3::UnitZ());
    const Detection& d = det_with.detect(grey(img), prior);
    VisionMeasurement m;
    if (d.found) {
      EXPECT_EQ(d.path, DetectPath::kSmall);
      // What 20 px of H determine well: where the H is seen from the camera (C ← T).
      const Vec3 p_TC =
          req.target_from_body.p + req.target_from_body.R * req.mount.body_from_camera.p;
      const Vec3 t_CT = -R_TC.transpose() * p_TC;
      const Vec3 e = d.pose.t_CT - t_CT;
      const Vec3 axis = t_CT.normalized();
      const double along = e.dot(axis);
      across_sq += (e - along * axis).squaredNorm();
      range_sq += along * along;
      m.status = VisionStatus::kOk;
      // Body in T from C ← T through the SPEC mount (as the estimator does).
      const Pose T_from_C{d.pose.R_CT.transpose(), -d.pose.R_CT.transpose() * d.pose.t_CT};
      const Pose& B_from_C = req.mount.body_from_camera;
      m.target_from_body.R = T_from_C.R * B_from_C.R.transpose();
      m.target_from_body.p = T_from_C.p - m.target_from_body.R * B_from_C.p;
    }
    stats.add(m, req.target_from_body);
  }
  const double across = std::sqrt(across_sq / std::max(1, stats.detected));
  const double range = std::sqrt(range_sq / std::max(1, stats.detected));
  std::printf(
      "H %.0f–%.0f px: found %d/%d (frame scale alone %d); H in C: across %.2f cm, range "
      "%.2f cm; body in T: RMSE x %.2f y %.2f z %.2f cm, roll %.2f pitch %.2f yaw %.2f°\n",
      min_len, max_len, stats.detected, n, found_without, 100 * across, 100 * range,
      100 * stats.rmse(0), 100 * stats.rmse(1), 100 * stats.rmse(2), rad_to_deg(stats.rmse(3)),
      rad_to_deg(stats.rmse(4)), rad_to_deg(stats.rmse(5)));
  EXPECT_LT(max_len, 34) << "the sequence must stay small";
  EXPECT_GE(stats.detection_rate(), 0.95);
  EXPECT_LT(found_without, stats.detected / 2) << "the frame-scale search should not need this";
  // A 5 cm H at 1.5 m: one pixel is 2.5 mm across the view, and the range is known to the
  // H's scale (≈ 1 % per 0.2 px of 20).
  EXPECT_LT(across, 0.005);
  EXPECT_LT(range, 0.03);
  EXPECT_LT(stats.rmse(5), deg_to_rad(1.0));
  // The body's position in T goes through the deck's relative tilt, which perspective barely
  // shows on a marker 1/30 of the distance across (1° of tilt changes its image by ~0.01 px):
  // roll/pitch errors of 1–2° × 1.5 m. Gravity (the IMU) picks the IPPE branch; the EKF
  // weighs the rest by the covariance.
  EXPECT_LT(std::hypot(stats.rmse(0), stats.rmse(1)), 0.10);
  EXPECT_LT(std::hypot(stats.rmse(3), stats.rmse(4)), deg_to_rad(4.0));
}

TEST(SmallMarker, TracksThroughASequenceWithoutAllocating) {
  Fixture& f = fixture();
  std::vector<std::vector<std::uint8_t>> imgs;
  // 40 frames of a 150-frame sweep at 20 fps: the H moves 3–8 px a frame.
  const auto reqs = sequence(150, 11);
  for (std::size_t i = 0; i < 40; ++i) {
    imgs.push_back(f.renderer.render(reqs[i]));
  }
  // Marker-free frames in between: the acquisition search runs on them too.
  auto empty = reqs[3];
  empty.h.draw_marker = false;
  empty.h.clutter_count = 16;
  const auto blank = f.renderer.render(empty);
  HMarkerEstimator est(f.camera, f.target);
  est.process(grey(imgs[0]), 0, 0);  // warm-up
  AllocationScope scope;
  int ok = 0, tracked = 0, false_hits = 0;
  for (std::size_t i = 1; i < imgs.size(); ++i) {
    const auto t = static_cast<std::int64_t>(i) * 50'000'000;
    const VisionMeasurement m = est.process(grey(imgs[i]), i, t);
    ok += m.ok();
    tracked += m.ok() && (m.flags & kFlagTracking) != 0;
    if (i % 10 == 0) {
      false_hits += est.process(grey(blank), i, t + 1).ok();
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(ok, static_cast<int>(imgs.size()) - 2);
  EXPECT_EQ(false_hits, 0);
  // After each marker-free frame the H is acquired again; otherwise it is tracked.
  EXPECT_GE(tracked, ok - 3) << "tracked " << tracked << " of " << ok << " fixes";
}

TEST(SmallMarker, MarkerFreeDecksGiveNothing) {
  Fixture& f = fixture();
  HMarkerDetector det(f.camera.model, HModel::from_target(f.target), DetectorParams{});
  int hits = 0, searched = 0;
  auto reqs = sequence(40, 23);
  for (auto& r : reqs) {
    r.h.draw_marker = false;
    r.h.clutter_count = 24;
    const auto img = f.renderer.render(r);
    hits += det.detect(grey(img), {}).found;
    searched += static_cast<int>(det.small_marker_stats()->searched);
  }
  EXPECT_EQ(hits, 0);
  EXPECT_GT(searched, 0) << "clutter should offer H-sized blobs to reject";
}

TEST(SmallMarker, SettingsTurnItOffAndBoundIt) {
  TomlDocument doc = TomlDocument::parse(
      "[hmarker]\nsmall_marker = false\nsmall_marker_candidates = 4\n"
      "small_marker_track_below_px = 0\n",
      "test.toml");
  TableReader root = doc.root();
  TableReader t = root.table("hmarker");
  const HMarkerSettings s = read_hmarker_settings(t);
  EXPECT_FALSE(s.detector.small.enabled);
  EXPECT_EQ(s.detector.small.max_candidates, 4);
  EXPECT_EQ(s.detector.small.track_below_px, 0);
  Fixture& f = fixture();
  HMarkerDetector det(f.camera.model, HModel::from_target(f.target), s.detector);
  EXPECT_EQ(det.small_marker_stats(), nullptr);
  const auto img = f.renderer.render(sequence(4, 5)[1]);
  EXPECT_FALSE(det.detect(grey(img), {}).found) << "a 20 px H needs the small-marker search";
  TomlDocument bad = TomlDocument::parse("[hmarker]\nsmall_marker_candidates = 0\n", "bad.toml");
  TableReader broot = bad.root();
  TableReader bt = broot.table("hmarker");
  EXPECT_THROW(read_hmarker_settings(bt), std::exception);
}

}  // namespace
}  // namespace deckhand::hmarker
