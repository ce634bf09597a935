#include "vision/hmarker/calibration/render_calibration.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "render/det_math.h"
#include "render/pose_math.h"
#include "render/random.h"
#include "render/renderer.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

namespace {

// Pixel margin the whole H keeps from the image border (EDLines needs its smoothing and Sobel
// support around an edge to find it).
constexpr double kViewMarginPx = 6.0;

struct FramePose {
  Pose target_from_body;
  std::array<Vec2, 12> outline_px{};
  double altitude_m = 0;
};

// Target-origin position in the camera P_C and the rotation R_TB give the body pose; false when
// some vertex of the H is out of view (or behind the camera).
bool pose_for(const CameraModel& cam, const HModel& m, const Mat3& R_TB, const Vec3& P_C,
              FramePose& out) {
  const CameraMount mount = CameraMount::spec_default();
  Pose T_C;  // target ← camera
  T_C.R = R_TB * mount.body_from_camera.R;
  T_C.p = -render::rotate(T_C.R, P_C);
  out.target_from_body = render::compose(T_C, mount.body_from_camera.inverse());
  const Intrinsics& k = cam.intrinsics();
  for (std::size_t i = 0; i < m.vertex.size(); ++i) {
    const Vec3 P =
        render::rotate_transposed(T_C.R, Vec3(m.vertex[i].x(), m.vertex[i].y(), 0.0)) + P_C;
    const auto px = cam.project(P);
    if (!px || !cam.in_image(*px, kViewMarginPx)) {
      return false;
    }
    out.outline_px[i] = {k.fx * P.x() / P.z() + k.cx, k.fy * P.y() / P.z() + k.cy};
  }
  out.altitude_m = P_C.z();
  return true;
}

// A random pose at altitude h: deck roll and pitch in ±max_tilt, any yaw, the H's centre at a
// random pixel, pulled toward the principal point until the whole H is in view.
bool random_pose(const CameraModel& cam, const HModel& m, double h, double max_tilt_rad,
                 render::Xoshiro256& rng, FramePose& out) {
  const EulerZyx e{rng.uniform(-max_tilt_rad, max_tilt_rad),
                   rng.uniform(-max_tilt_rad, max_tilt_rad), rng.uniform(-kPi, kPi)};
  const Mat3 R_TB = render::rotation_from_euler_det(e);
  const Intrinsics& k = cam.intrinsics();
  const Vec2 c(k.cx, k.cy);
  // One draw per statement: a call's arguments are evaluated in an unspecified order (GCC:
  // right to left on x86-64/i686, left to right on aarch64/armhf), so Vec2(draw, draw) gave the
  // architectures different poses. y first, then x: the order x86-64 had.
  const double v_px = rng.uniform(-0.5, cam.height() - 0.5);
  const double u_px = rng.uniform(-0.5, cam.width() - 0.5);
  const Vec2 u(u_px, v_px);
  for (int i = 20; i >= 0; --i) {
    const Vec2 px = c + (i / 20.0) * (u - c);
    const auto xn = cam.undistort_pixel(px);
    if (xn && pose_for(cam, m, R_TB, h * Vec3(xn->x(), xn->y(), 1.0), out)) {
      return true;
    }
  }
  return false;
}

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

std::vector<double> grid_altitudes(const RenderGrid& g) {
  std::vector<double> h;
  h.reserve(static_cast<std::size_t>(std::max(g.steps, 0)));
  for (int i = 0; i < g.steps; ++i) {
    h.push_back(g.steps > 1
                    ? g.min_altitude_m + (g.max_altitude_m - g.min_altitude_m) * i / (g.steps - 1)
                    : g.min_altitude_m);
  }
  return h;
}

RenderGrid held_out_grid(const RenderGrid& g) {
  RenderGrid h = g;
  h.seed = render::mix64(g.seed ^ 0x68656c646f7574ull);  // "heldout"
  return h;
}

void validate_render_grid(const CameraFile& camera, const TargetFile& target, const RenderGrid& g) {
  if (!target.is_h_marker()) {
    throw ConfigError(target.source +
                      ": not an h-marker target (kind \"moire\"); the cascade "
                      "calibration needs kind = \"h-marker\"");
  }
  if (!(g.min_altitude_m >= 0.05 && g.max_altitude_m <= 100.0)) {
    throw ConfigError("altitudes must lie in 0.05–100 m (got " + fmt(g.min_altitude_m) + "–" +
                      fmt(g.max_altitude_m) + " m)");
  }
  if (!(g.min_altitude_m < g.max_altitude_m)) {
    throw ConfigError("--min-altitude " + fmt(g.min_altitude_m) +
                      " m must be below --max-altitude " + fmt(g.max_altitude_m) + " m");
  }
  if (g.steps < 3) {
    throw ConfigError("--steps " + std::to_string(g.steps) +
                      ": the curves a/(h+b)+c need at least 3 altitudes");
  }
  if (g.frames_per_step < 1) {
    throw ConfigError("--frames-per-step " + std::to_string(g.frames_per_step) +
                      " must be at least 1");
  }
  if (!(g.max_tilt_deg >= 0 && g.max_tilt_deg < 60)) {
    throw ConfigError("deck tilt must lie in 0–60°");
  }
  // The whole H, level and centred, must fit in the view at the lowest altitude.
  const HModel m = HModel::from_target(std::get<HMarkerTarget>(target.target));
  FramePose p;
  const CameraModel& cam = camera.model;
  const Intrinsics& k = cam.intrinsics();
  const auto xn = cam.undistort_pixel({k.cx, k.cy});
  if (!xn ||
      !pose_for(cam, m, Mat3::Identity(), g.min_altitude_m * Vec3(xn->x(), xn->y(), 1.0), p)) {
    throw ConfigError(camera.source + ": the H of " + target.source + " (" + fmt(m.length_m) +
                      " × " + fmt(m.width_m) + " m) does not fit in the view at " +
                      fmt(g.min_altitude_m) + " m; raise --min-altitude");
  }
}

std::vector<CalibrationFrame> render_calibration_frames(const CameraFile& camera,
                                                        const TargetFile& target,
                                                        const RenderGrid& g) {
  validate_render_grid(camera, target, g);
  const CameraModel& cam = camera.model;
  const HModel model = HModel::from_target(std::get<HMarkerTarget>(target.target));
  render::Renderer renderer(camera, target);
  // Only the stages up to the feature points matter: no cascade ROI is examined, no fallback.
  DetectorParams dp;
  dp.max_candidates = 0;
  dp.full_frame_fallback = false;
  auto detector = std::make_unique<HMarkerDetector>(cam, model, dp);
  Plane<std::uint8_t> luma(cam.width(), cam.height());
  std::vector<std::uint8_t> image(renderer.frame_bytes());
  const double max_tilt = g.max_tilt_deg * kPi / 180.0;
  const std::vector<double> hs = grid_altitudes(g);
  std::vector<CalibrationFrame> frames;
  for (std::size_t s = 0; s < hs.size(); ++s) {
    for (int j = 0; j < g.frames_per_step; ++j) {
      const std::uint64_t key =
          render::mix64(render::mix64(g.seed) ^ (static_cast<std::uint64_t>(s) << 32) ^
                        static_cast<std::uint64_t>(j) ^ (g.marker ? 0ull : 0x8000000000000000ull));
      render::Xoshiro256 rng(key);
      FramePose fp;
      // Tilted and offset, a pose may not fit where the level centred one does: redraw.
      bool ok = false;
      for (int attempt = 0; attempt < 64 && !ok; ++attempt) {
        ok = random_pose(cam, model, hs[s], max_tilt, rng, fp);
      }
      if (!ok) {
        throw ConfigError(camera.source + ": no deck pose within ±" + fmt(g.max_tilt_deg) +
                          "° keeps the whole H of " + target.source + " in view at " + fmt(hs[s]) +
                          " m; raise --min-altitude");
      }
      render::RenderRequest r;
      r.target_from_body = fp.target_from_body;
      r.seed = key;
      r.scene_seed = render::mix64(key);
      r.supersample = 2;
      // Contrast varies between decks and lighting; the two-peak thresholds follow it.
      r.h.paint_dn = rng.uniform(180.0, 235.0);
      r.h.deck_dn = rng.uniform(25.0, 70.0);
      r.h.draw_marker = g.marker;
      r.h.draw_ring = g.marker || j % 3 == 0;
      r.h.clutter_count = g.clutter;
      renderer.render_into(r, image);
      const ImageView raw = make_view(image, cam.pixel_format(), cam.width(), cam.height());
      const ImageView grey = luma_view(raw, luma);
      frames.push_back(capture_calibration_frame(*detector, grey, fp.altitude_m,
                                                 g.marker ? &fp.outline_px : nullptr));
    }
  }
  return frames;
}

}  // namespace deckhand::hmarker
