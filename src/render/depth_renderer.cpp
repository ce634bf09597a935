#include "render/depth_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "render/random.h"

namespace deckhand::render {
namespace {

constexpr double kFlyingThreshold_m = 0.05;

struct DepthRay {
  bool ok = false;
  Vec3 r_D = Vec3::Zero();  // (x, y, 1): z-depth is the ray parameter
};

DepthRay pixel_ray(const CameraModel& model, double u, double v) {
  DepthRay ray;
  if (const auto xn = model.undistort_pixel(Vec2(u, v))) {
    ray.ok = true;
    ray.r_D = Vec3(xn->x(), xn->y(), 1.0);
  }
  return ray;
}

// Radial distance to the first surface along r_D from the depth camera at `T_D`, and whether it
// is the deck; 0 when the ray returns nothing (pointing up, or the surfaces behind the camera).
struct Hit {
  double radial_m = 0.0;
  bool deck = false;
};

// Crossing-number test (the H outline is not convex).
bool inside(const std::array<Vec2, 12>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

bool on_paint(const HMarkerTarget& h, const std::array<Vec2, 12>& outline, double x, double y) {
  const double r2 = x * x + y * y;
  const double r_out = h.ring_outer_radius_m, r_in = h.ring_outer_radius_m - h.ring_width_m;
  if (h.ring_width_m > 0.0 && r2 <= r_out * r_out && r2 >= r_in * r_in) {
    return true;
  }
  return inside(outline, x, y);
}

// `outline`: the marker's H in T, or null for the bare deck (no paint bias).
Hit trace(const Pose& T_D, const Vec3& r_D, const DepthSceneOptions& scene,
          const std::array<Vec2, 12>* outline) {
  const Vec3 o = T_D.p;
  const Vec3 d = T_D.R * r_D;
  const double len = r_D.norm();
  Hit h;
  if (d.z() <= 0.0) {
    return h;
  }
  if (o.z() < 0.0) {
    const double t = -o.z() / d.z();
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    if (std::abs(x) <= scene.deck_half_size_m && std::abs(y) <= scene.deck_half_size_m) {
      h.radial_m = t * len;
      if (outline != nullptr && scene.marker && scene.paint_range_bias_m != 0.0 &&
          on_paint(*scene.marker, *outline, x, y)) {
        h.radial_m += scene.paint_range_bias_m;
      }
      h.deck = true;
      return h;
    }
  }
  const double tf = (scene.floor_drop_m - o.z()) / d.z();
  if (tf > 0.0) {
    h.radial_m = tf * len;
  }
  return h;
}

void check(const DepthCamera& cam, const DepthRenderRequest& req) {
  const DepthSceneOptions& s = req.scene;
  if (s.supersample < 1 || s.supersample > 8) {
    throw std::invalid_argument("depth render: supersample must be 1..8");
  }
  if (!(s.invalid_fraction >= 0.0 && s.invalid_fraction <= 1.0)) {
    throw std::invalid_argument("depth render: invalid_fraction must be in [0, 1]");
  }
  if (!(s.deck_half_size_m > 0.0) || !(s.floor_drop_m >= 0.0)) {
    throw std::invalid_argument("depth render: deck size must be > 0 and floor drop >= 0");
  }
  if (!(s.fixed_pattern_sigma_m >= 0.0) || !std::isfinite(s.paint_range_bias_m)) {
    throw std::invalid_argument(
        "depth render: fixed-pattern sigma must be >= 0, paint bias finite");
  }
  if (!req.target_from_body.p.allFinite() || !req.target_from_body.R.allFinite()) {
    throw std::invalid_argument("depth render: non-finite pose");
  }
  (void)cam;
}

}  // namespace

DepthRenderer::DepthRenderer(const DepthCamera& camera) : camera_(camera) {}

DepthRenderStats DepthRenderer::render_into(const DepthRenderRequest& req,
                                            std::span<std::uint16_t> out) const {
  const CameraModel& m = camera_.model;
  const int w = m.width(), hgt = m.height();
  if (out.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(hgt)) {
    throw std::invalid_argument("depth render: output buffer has the wrong size");
  }
  check(camera_, req);
  const Pose T_D = camera_pose_in_target(req.target_from_body, req.mount) * camera_.main_from_depth;
  const DepthSceneOptions& scene = req.scene;
  const int S = scene.supersample;
  const std::array<Vec2, 12> outline =
      scene.marker ? scene.marker->vertices() : std::array<Vec2, 12>{};
  GaussianSampler gauss(req.seed);
  GaussianSampler pattern(scene.scene_seed);
  Xoshiro256 dropout(req.seed ^ 0x5bd1e995u);
  DepthRenderStats st;
  for (int v = 0; v < hgt; ++v) {
    for (int u = 0; u < w; ++u) {
      // Both draws always happen, so one pixel's outcome does not shift the others' noise.
      const double g = gauss.next();
      const double fpn = pattern.next() * scene.fixed_pattern_sigma_m;
      const bool dropped = dropout.uniform() < scene.invalid_fraction;
      double sum_w = 0.0, sum_wr = 0.0, lo = 1e300, hi = 0.0;
      int deck = 0, returns = 0;
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const DepthRay ray = pixel_ray(m, u - 0.5 + (i + 0.5) / S, v - 0.5 + (j + 0.5) / S);
          if (!ray.ok) {
            continue;
          }
          const Hit hit = trace(T_D, ray.r_D, scene, &outline);
          if (hit.radial_m <= 0.0) {
            continue;
          }
          const double wt = 1.0 / (hit.radial_m * hit.radial_m);  // returned amplitude ∝ 1/d²
          sum_w += wt;
          sum_wr += wt * hit.radial_m;
          lo = std::min(lo, hit.radial_m);
          hi = std::max(hi, hit.radial_m);
          deck += hit.deck ? 1 : 0;
          ++returns;
        }
      }
      std::uint16_t counts = 0;
      if (returns > 0 && !dropped) {
        double radial = sum_wr / sum_w;
        if (hi - lo > kFlyingThreshold_m && radial - lo > kFlyingThreshold_m &&
            hi - radial > kFlyingThreshold_m) {
          ++st.flying_pixels;
        }
        if (scene.noise) {
          radial += camera_.noise_sigma_m(radial) * g;
        }
        radial += fpn;
        double value = radial;
        if (camera_.kind == DepthKind::kZ) {
          const DepthRay c = pixel_ray(m, u, v);
          value = c.ok ? radial / c.r_D.norm() : 0.0;
        }
        if (value >= camera_.min_range_m && value <= camera_.max_range_m) {
          const double q = std::floor(value / camera_.scale_m + 0.5);
          counts = q >= 1.0 && q <= 65535.0 ? static_cast<std::uint16_t>(q) : 0;
        }
      }
      st.deck_pixels += deck == S * S ? 1 : 0;
      st.invalid_pixels += counts == 0 ? 1 : 0;
      out[static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)] =
          counts;
    }
  }
  return st;
}

std::vector<std::uint16_t> DepthRenderer::render(const DepthRenderRequest& req,
                                                 DepthRenderStats* stats) const {
  std::vector<std::uint16_t> out(static_cast<std::size_t>(camera_.model.width()) *
                                 static_cast<std::size_t>(camera_.model.height()));
  const DepthRenderStats s = render_into(req, out);
  if (stats != nullptr) {
    *stats = s;
  }
  return out;
}

double DepthRenderer::deck_depth_m(const DepthRenderRequest& req, double u, double v) const {
  const Pose T_D = camera_pose_in_target(req.target_from_body, req.mount) * camera_.main_from_depth;
  const DepthRay ray = pixel_ray(camera_.model, u, v);
  if (!ray.ok) {
    return 0.0;
  }
  const Hit hit = trace(T_D, ray.r_D, req.scene, nullptr);  // the deck itself, without paint
  if (!hit.deck) {
    return 0.0;
  }
  return camera_.kind == DepthKind::kZ ? hit.radial_m / ray.r_D.norm() : hit.radial_m;
}

}  // namespace deckhand::render
