#pragma once
// Nested-target scenes for the issue-20 tests and the devtool: the reference camera of each
// family over its nested target (cam-moire over MT-1N, cam-pelican over H-1N), rendered by the
// project renderer, with the nested estimator (or one marker's estimator alone) behind the
// factory. Poses of a landing: the camera over the target centre within a lateral disc that
// shrinks with the altitude (4 % of it + 4 mm), near level (±4°), any yaw; "realistic" lights
// (hotspots, brightness spread) and the motion blur of a landing's last metre (up to 0.15 m/s
// in any direction and 10°/s during the 8 ms exposure: 6 px at 0.2 m on cam-pelican).
//
// Header-only test support; reentrant.
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "replay/estimator_factory.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_estimator.h"
#include "vision/moire/moire_estimator.h"
#include "vision/nested/nested_factory.h"

namespace deckhand::nested::test {

enum class Family { kMoire, kH };

inline std::string source_path(const std::string& rel) {
  return std::string(DECKHAND_SOURCE_DIR) + "/" + rel;
}
inline CameraFile camera_of(Family f) {
  return load_camera_file(source_path(f == Family::kMoire ? "config/cameras/cam-moire.toml"
                                                          : "config/cameras/cam-pelican.toml"));
}
inline TargetFile nested_target(Family f) {
  return load_target_file(source_path(f == Family::kMoire ? "config/targets/mt1-nested.toml"
                                                          : "config/targets/h1-nested.toml"));
}
inline TargetFile reference_target(Family f) {
  return load_target_file(
      source_path(f == Family::kMoire ? "config/targets/mt1.toml" : "config/targets/h1.toml"));
}

inline Pose pose_of(double x, double y, double z, double roll_deg, double pitch_deg,
                    double yaw_deg) {
  return {rotation_from_euler({deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)}),
          Vec3(x, y, z)};
}

struct SceneOptions {
  double tilt_max_deg = 4.0;
  double lateral_share = 0.04;   // lateral disc radius: share of the altitude ...
  double lateral_min_m = 0.004;  // ... plus this
  bool realistic = true;
  bool any_yaw = true;
  double yaw_deg = 0;            // when !any_yaw
  double max_speed_m_s = 0.15;   // motion blur: the speed during the exposure, any direction
  double max_rate_deg_s = 10.0;  // ... and the angular rate (a landing's last metre)
};

struct Scene {
  render::RenderRequest request;
  Pose truth;
};

// A landing pose at camera height h over the target (the body is the camera: SPEC §1 mount).
inline Scene landing_scene(std::mt19937_64& rng, double h, const SceneOptions& o) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  double x = 0, y = 0;
  do {
    x = u(rng);
    y = u(rng);
  } while (x * x + y * y > 1.0);
  const double r = o.lateral_share * h + o.lateral_min_m;
  const double yaw = o.any_yaw ? 180.0 * u(rng) : o.yaw_deg;
  // One draw per statement: the order in which a call's arguments are evaluated is unspecified
  // (GCC evaluates them right to left on x86-64 and i686, left to right on aarch64 and armhf),
  // so draws inside one argument list gave each architecture a different scene (the nested
  // golden frames differed on aarch64). The order is the one x86-64 had: pitch, then roll;
  // the velocity's z, y, then x (the goldens and the recorded figures stay as they were).
  const double pitch = o.tilt_max_deg * u(rng);
  const double roll = o.tilt_max_deg * u(rng);
  Scene s;
  s.truth = pose_of(r * x, r * y, -h, roll, pitch, yaw);
  s.request.target_from_body = s.truth;
  s.request.seed = rng();
  s.request.scene_seed = 7;
  if (o.realistic) {
    s.request.moire.lights = render::random_light_appearance(rng(), 1.2e-3, 0.3);
    const double half_exposure = 0.004;
    Vec3 v;
    v.z() = u(rng);
    v.y() = u(rng);
    v.x() = u(rng);
    v *= o.max_speed_m_s * u01(rng) / std::max(v.norm(), 1e-9);
    const double w = deg_to_rad(o.max_rate_deg_s);
    Pose end = s.truth;
    end.p += v * half_exposure;
    end.R = s.truth.R * rotation_from_euler({w * u(rng) * half_exposure, w * u(rng) * half_exposure,
                                             w * u(rng) * half_exposure});
    s.request.target_from_body_end = end;
  }
  return s;
}

// Errors: x, y, z [m]; roll, pitch, yaw [deg] (yaw wrapped).
struct PoseError {
  std::array<double, 6> e{};
};
inline PoseError pose_error(const Pose& got, const Pose& truth) {
  PoseError p;
  const EulerZyx a = euler_from_rotation(got.R), b = euler_from_rotation(truth.R);
  for (int i = 0; i < 3; ++i) {
    p.e[static_cast<std::size_t>(i)] = got.p[i] - truth.p[i];
  }
  p.e[3] = rad_to_deg(wrap_pi(a.roll_rad - b.roll_rad));
  p.e[4] = rad_to_deg(wrap_pi(a.pitch_rad - b.pitch_rad));
  p.e[5] = rad_to_deg(wrap_pi(a.yaw_rad - b.yaw_rad));
  return p;
}

// Which estimator a rig runs: the nested one, or one marker's own estimator alone (the outer:
// the reference estimator on the nested target; the inner: the inner's estimator as the nested
// factory configures it), or the reference estimator on the reference target.
enum class Mode { kNested, kOuterOnly, kInnerOnly };

struct Rig {
  Family family;
  CameraFile cam;
  TargetFile tf;
  render::Renderer renderer;
  std::unique_ptr<PoseEstimator> est;
  std::vector<std::uint8_t> frame;

  Rig(Family f, Mode mode, const TargetFile& target, const replay::EstimatorSettings& settings = {})
      : family(f), cam(camera_of(f)), tf(target), renderer(cam, tf), frame(renderer.frame_bytes()) {
    if (mode == Mode::kNested) {
      est = replay::make_estimator(cam, tf, settings);
      return;
    }
    TargetFile one = tf;
    if (mode == Mode::kInnerOnly) {
      one.target = tf.inner->target;
    }
    one.inner.reset();
    if (mode == Mode::kInnerOnly && f == Family::kH) {
      est = std::make_unique<hmarker::HMarkerEstimator>(
          cam, std::get<HMarkerTarget>(one.target),
          inner_h_settings(settings.hmarker, std::get<HMarkerTarget>(tf.target), *tf.inner,
                           settings.nested));
    } else {
      est = replay::make_estimator(cam, one, settings);
    }
  }
  ImageView view() const {
    return make_view(frame, cam.model.pixel_format(), cam.model.width(), cam.model.height());
  }
  VisionMeasurement run(const render::RenderRequest& r, std::uint64_t n, std::int64_t t) {
    renderer.render_into(r, frame);
    return est->process(view(), n, t);
  }
  // The inner marker's pose in T from an inner-only rig.
  Pose to_target(const Pose& p) const { return tf.inner->target_from_inner * p; }
};

}  // namespace deckhand::nested::test
