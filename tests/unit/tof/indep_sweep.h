#pragma once
// The sweeps of test_tof_independent: H-1 poses over the deck (SPEC §4 envelope and below it,
// down to the last metre of a landing), frames from the independent generator (indep_depth.h)
// or the project's renderer, the deck plane fitted through DeckTracker as replay and the daemon
// run it, with the marker pose that places the region and the paint mask off by its σ.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "render/depth_renderer.h"
#include "tests/unit/tof/indep_depth.h"
#include "tests/unit/tof/tof_scenes.h"
#include "vision/tof/deck_tracker.h"

namespace deckhand::tof::test {

inline std::string pmd_path() {
  return std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/tof-pmd-165x120.toml";
}

// One deck-plane case: the truth, the plane and its σ.
struct PlaneCase {
  double height_m = 0, roll_rad = 0, pitch_rad = 0;
  bool ok = false;
  DeckPlane plane;
  double err_height_m = 0, err_roll_rad = 0, err_pitch_rad = 0;
  double sigma_height_m = 0, sigma_roll_rad = 0, sigma_pitch_rad = 0;
  double tilt_err_deg() const {
    return 180.0 / kPi * std::max(std::abs(err_roll_rad), std::abs(err_pitch_rad));
  }
};

// Uniform in [a, b) from a SplitMix64 stream (the sweep's own; poses are not the frames' seeds).
struct SweepRng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform(double a, double b) { return a + (b - a) * ((next() >> 11) * 0x1.0p-53); }
  double gauss() {
    const double u1 = 1.0 - uniform(0, 1), u2 = uniform(0, 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

// A body pose `height_m` above the deck, rolled and pitched, at `yaw`, placed so that the
// marker centre is seen by the depth camera at pixel (u, v).
inline indep::IndepBodyPose aim_at_marker(const indep::IndepCamera& cam, double height_m,
                                          double roll, double pitch, double yaw, double u,
                                          double v) {
  indep::IndepBodyPose b;
  b.roll = roll;
  b.pitch = pitch;
  b.yaw = yaw;
  const indep::M3 R_TB = indep::indep_rot_zyx(roll, pitch, yaw);
  indep::M3 R_BC;
  R_BC << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const indep::V3 d = (R_TB * R_BC * cam.R_CD * indep::indep_pixel_ray(cam, u, v)).normalized();
  const indep::V3 lever = R_TB * (R_BC * cam.p_CD);  // D's centre from B's origin, in T
  // The depth camera's centre o = -t d (the marker at T's origin); B's origin is o - lever.
  const double t = (height_m + lever.z()) / d.z();
  b.p = -t * d - lever;
  return b;
}

inline Pose to_pose(const indep::IndepBodyPose& b) {
  Pose p;
  p.R = rotation_from_euler({b.roll, b.pitch, b.yaw});
  p.p = b.p;
  return p;
}

// The marker pose the region and the paint mask come from: the truth off by (σ_lateral,
// σ_height, σ_tilt, σ_yaw) × `error_scale` per axis, independently (not the image-consistent
// errors of a real PnP: the worse case for the mask).
struct MarkerError {
  // The H estimator's σ on its renders (docs/accuracy.md: 0.04–0.17 cm, 0.01–0.05°).
  double lateral_m = 0.002, height_m = 0.003, tilt_rad = 0.05 * kPi / 180,
         yaw_rad = 0.1 * kPi / 180;
};
inline Pose perturbed(const Pose& truth, const MarkerError& e, double error_scale, SweepRng& rng) {
  Pose m = truth;
  m.p += error_scale *
         Vec3(e.lateral_m * rng.gauss(), e.lateral_m * rng.gauss(), e.height_m * rng.gauss());
  m.R = truth.R * rotation_from_euler({error_scale * e.tilt_rad * rng.gauss(),
                                       error_scale * e.tilt_rad * rng.gauss(),
                                       error_scale * e.yaw_rad * rng.gauss()});
  return m;
}
inline Eigen::Matrix<double, 6, 6> marker_covariance(const MarkerError& e) {
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  c(0, 0) = c(1, 1) = e.lateral_m * e.lateral_m;
  c(2, 2) = e.height_m * e.height_m;
  c(3, 3) = c(4, 4) = e.tilt_rad * e.tilt_rad;
  c(5, 5) = e.yaw_rad * e.yaw_rad;
  return c;
}

inline void to_bytes(const std::vector<std::uint16_t>& counts, std::vector<std::uint8_t>& bytes) {
  bytes.resize(2 * counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    bytes[2 * i] = static_cast<std::uint8_t>(counts[i] & 0xff);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(counts[i] >> 8);
  }
}

inline PlaneCase judge(const DeckPlane& p, const Pose& truth) {
  PlaneCase c;
  const EulerZyx e = euler_from_rotation(truth.R);
  c.height_m = -truth.p.z();
  c.roll_rad = e.roll_rad;
  c.pitch_rad = e.pitch_rad;
  c.plane = p;
  c.ok = p.ok();
  if (c.ok) {
    c.err_height_m = p.height_m - c.height_m;
    c.err_roll_rad = wrap_pi(p.roll_rad - c.roll_rad);
    c.err_pitch_rad = p.pitch_rad - c.pitch_rad;
    c.sigma_height_m = std::sqrt(p.covariance(0, 0));
    c.sigma_roll_rad = std::sqrt(p.covariance(1, 1));
    c.sigma_pitch_rad = std::sqrt(p.covariance(2, 2));
  }
  return c;
}

// A sweep pose: `height_m` above the deck, roll and pitch uniform in ±15°, any yaw, the marker
// centre seen anywhere within ±`spread` of the depth image's centre (fractions of its size).
struct SweepPose {
  indep::IndepBodyPose body;
  Pose truth;
};
inline SweepPose sweep_pose(const indep::IndepCamera& cam, SweepRng& rng, double height_m,
                            double spread = 0.35) {
  SweepPose s;
  s.body = aim_at_marker(cam, height_m, deg_to_rad(rng.uniform(-15, 15)),
                         deg_to_rad(rng.uniform(-15, 15)), deg_to_rad(rng.uniform(-180, 180)),
                         rng.uniform(0.5 - spread, 0.5 + spread) * (cam.width - 1),
                         rng.uniform(0.5 - spread, 0.5 + spread) * (cam.height - 1));
  s.truth = to_pose(s.body);
  return s;
}

// DeckTracker as replay and the daemon run it, fed one frame and one marker pose at a time.
struct PlaneRig {
  DepthCamera cam = pmd();
  HMarkerTarget marker = h1();
  CameraMount mount = CameraMount::spec_default();
  DeckTracker tracker;
  std::vector<std::uint8_t> bytes;
  std::int64_t t_ns = 1'000'000'000;
  DeckMeasurement last;

  explicit PlaneRig(const DeckTrackerSettings& s = {}) : tracker(cam, mount, marker, s) {}

  // The marker pose (with the σ `claimed`) captured `age_s` before the depth frame.
  PlaneCase measure(const std::vector<std::uint16_t>& counts, const Pose& truth,
                    const Pose& marker_pose, const MarkerError& claimed = {}, double age_s = 0.0) {
    to_bytes(counts, bytes);
    t_ns += 1'000'000'000;
    tracker.set_marker_pose(marker_pose, t_ns - static_cast<std::int64_t>(age_s * 1e9),
                            marker_covariance(claimed));
    last = tracker.measure(bytes, t_ns);
    return judge(last.plane, truth);
  }
};

// Per axis, over a set of cases: RMSE, median |error|/σ, the fraction within 5σ.
struct AxisFigures {
  int n = 0;
  double rmse = 0, median_ratio = 0, within5 = 0, max_ratio = 0;
};
inline AxisFigures axis_figures(const std::vector<double>& err, const std::vector<double>& sigma,
                                double sigma_scale = 1.0) {
  AxisFigures f;
  f.n = static_cast<int>(err.size());
  if (f.n == 0) {
    return f;
  }
  std::vector<double> ratio(err.size());
  double s2 = 0;
  int in5 = 0;
  for (std::size_t i = 0; i < err.size(); ++i) {
    s2 += err[i] * err[i];
    ratio[i] = std::abs(err[i]) / (sigma_scale * sigma[i]);
    in5 += ratio[i] <= 5.0 ? 1 : 0;
    f.max_ratio = std::max(f.max_ratio, ratio[i]);
  }
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<long>(ratio.size() / 2), ratio.end());
  f.median_ratio = ratio[ratio.size() / 2];
  f.rmse = std::sqrt(s2 / f.n);
  f.within5 = static_cast<double>(in5) / f.n;
  return f;
}

}  // namespace deckhand::tof::test
