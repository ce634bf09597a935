#pragma once
// Random MT-1 scenes for the moiré tests and the accuracy program (bench/moire): a body pose in
// an altitude band and attitude class with every light in view, and the "realistic"
// render settings — per-light hotspots and brightness that bias blob centroids by ~0.3–1.5 px,
// the camera file's read noise (5 DN), PSF (1.1 px) and gamma (2.2), and motion blur.
//
// Header-only test support; reentrant.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "targets/target_file.h"
#include "vision/moire/det_linalg.h"
#include "vision/moire/moire_estimator.h"

namespace deckhand::moire::test {

inline CameraFile cam_moire(PixelFormat f = PixelFormat::kYuyv) {
  CameraFile c =
      load_camera_file(std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml");
  c.model.set_pixel_format(f);
  return c;
}
inline TargetFile mt1() {
  return load_target_file(std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml");
}
inline const MoireTarget& moire_of(const TargetFile& t) {
  return std::get<MoireTarget>(t.target);
}

struct SceneClass {
  double altitude_lo_m = 0.30;
  double altitude_hi_m = 0.90;
  double tilt_max_deg = 5.0;     // roll and pitch uniform in ±this
  bool realistic = true;         // hotspots, brightness spread, motion blur
  double max_speed_mps = 0.3;    // motion blur: lateral speed during the exposure
  double max_rate_dps = 20.0;    // … and angular rate
  double edge_margin_px = 12.0;  // lights at least this far inside the image
};

struct Scene {
  render::RenderRequest request;
  Pose truth;  // body in T at mid-exposure
};

inline Pose pose_from(double x, double y, double z, double roll_deg, double pitch_deg,
                      double yaw_deg) {
  return {rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)}),
          Vec3(x, y, z)};
}

// True when every light projects inside the image with the margin.
inline bool lights_in_view(const CameraModel& cam, const MoireTarget& mt, const Pose& T_B,
                           double margin_px) {
  const Pose C_T = invert(compose(T_B, CameraMount::spec_default().body_from_camera));
  for (const auto& l : mt.lights) {
    const auto px = cam.project(mulv(C_T.R, Vec3(l.position_m.x(), l.position_m.y(), 0)) + C_T.p);
    if (!px || !cam.in_image(*px, margin_px)) {
      return false;
    }
  }
  return true;
}

inline Scene random_scene(std::mt19937_64& rng, const SceneClass& c, const CameraModel& cam,
                          const MoireTarget& mt) {
  std::uniform_real_distribution<double> uh(c.altitude_lo_m, c.altitude_hi_m),
      ut(-c.tilt_max_deg, c.tilt_max_deg), uyaw(-180.0, 180.0), u01(0.0, 1.0), us(-1.0, 1.0);
  Scene s;
  for (int attempt = 0;; ++attempt) {
    const double h = uh(rng);
    const double roll = ut(rng), pitch = ut(rng), yaw = uyaw(rng);
    // Lateral offset: any, as long as the lights stay in view (SPEC §3 envelope).
    const double lat = 0.45 * h;
    const Pose T_B = pose_from(lat * us(rng), lat * us(rng), -h, roll, pitch, yaw);
    if (lights_in_view(cam, mt, T_B, c.edge_margin_px)) {
      s.truth = T_B;
      break;
    }
  }
  s.request.target_from_body = s.truth;
  s.request.seed = rng();
  s.request.scene_seed = 7;
  s.request.noise = true;
  s.request.supersample = 2;
  if (c.realistic) {
    s.request.moire.lights = render::random_light_appearance(rng(), 1.2e-3, 0.3);
    // Constant-velocity motion over the exposure; the truth is the mid-exposure pose.
    const double half_exposure = 0.5 * 0.008;
    const double v = c.max_speed_mps * u01(rng), dir = 2 * kDetPi * u01(rng);
    const Vec3 w(deg_to_rad(c.max_rate_dps) * us(rng), deg_to_rad(c.max_rate_dps) * us(rng),
                 deg_to_rad(c.max_rate_dps) * us(rng));
    Pose end = s.truth;
    end.p += Vec3(v * det_cos(dir), v * det_sin(dir), 0.1 * v * us(rng)) * half_exposure;
    end.R = mul3(s.truth.R, rotation_exp(w * half_exposure));
    s.request.target_from_body_end = end;
  }
  return s;
}

// The truth's camera pose and the fringe phase at a window's start (the paper's n with it).
inline Vec3 camera_position(const Pose& T_B) {
  return compose(T_B, CameraMount::spec_default().body_from_camera).p;
}
inline double true_start_phase(const MoireEstimator& est, int window, const MoireTarget& mt,
                               const Pose& T_B) {
  const MoireWindow& w = *mt.window(kWindowNames[static_cast<std::size_t>(window)]);
  const double across =
      0.5 * (w.axis == MoireAxis::kX ? w.min_m.y() + w.max_m.y() : w.min_m.x() + w.max_m.x());
  const Vec3 q0 =
      w.axis == MoireAxis::kX ? Vec3(w.start_m, across, 0.0) : Vec3(across, w.start_m, 0.0);
  return est.optics()[static_cast<std::size_t>(window)].phase(q0 - camera_position(T_B));
}

// Errors of a measured body pose against the truth: x, y, z [m]; roll, pitch, yaw [deg].
struct PoseError {
  double e[6] = {};
};
inline PoseError pose_error(const Pose& got, const Pose& truth) {
  PoseError p;
  const EulerZyx a = det_euler_from_rotation(got.R), b = det_euler_from_rotation(truth.R);
  for (int i = 0; i < 3; ++i) {
    p.e[i] = got.p[i] - truth.p[i];
  }
  p.e[3] = rad_to_deg(det_wrap_pi(a.roll_rad - b.roll_rad));
  p.e[4] = rad_to_deg(det_wrap_pi(a.pitch_rad - b.pitch_rad));
  p.e[5] = rad_to_deg(det_wrap_pi(a.yaw_rad - b.yaw_rad));
  return p;
}

}  // namespace deckhand::moire::test
