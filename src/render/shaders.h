#pragma once
// Per-ray radiance of the two reference scenes (internal to the renderer). A shader is set up
// once per time sample (camera pose, scene options) and then evaluated for every sub-pixel ray
// in the rasteriser's inner loop, so everything here is inline and allocation-free.
//
// Radiance is linear, in units of the sensor's full scale at unit exposure gain. Value types
// holding spans into the request; valid for one render_into() call; reentrant.
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "geometry/pose.h"
#include "render/det_math.h"
#include "render/polygon.h"
#include "render/ruling.h"
#include "render/texture.h"

namespace deckhand::render {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

// One tabulated sub-pixel ray: undistorted normalised coordinates (the ray is (x, y, 1) in C).
struct Ray {
  float x, y;  // NaN where the distortion has no inverse
};

// Scene radiances (linear, full scale = 1). A backlight of 1.6 puts the brightest fringe
// (both rulings clear: 50 % transmission) at 0.8 of full scale.
inline constexpr float kBoardBlack = 0.02f;
inline constexpr double kBacklight = 1.6;
inline constexpr Rgb kLightRgb{0.85f, 0.07f, 0.05f};  // red LED behind a diffuser
inline constexpr float kFloorGrey = 0.16f;
inline constexpr float kBoardOccluder = 0.06f;

// The camera in the target frame for one time sample: R_TC row-major and p_TC.
struct FrameGeometry {
  double R[9];
  double o[3];
};

// Ray (xn, yn, 1) in C → direction in T and its hit with the plane z = plane_z.
struct PlaneHit {
  double dx, dy, dz;  // direction in T (not normalised)
  double t;           // o + t·d is the hit
  double x, y;
};

inline bool hit_plane(const FrameGeometry& g, double xn, double yn, double plane_z,
                      PlaneHit& h) noexcept {
  h.dx = g.R[0] * xn + g.R[1] * yn + g.R[2];
  h.dy = g.R[3] * xn + g.R[4] * yn + g.R[5];
  h.dz = g.R[6] * xn + g.R[7] * yn + g.R[8];
  if (!(h.dz > 1e-12) || !(g.o[2] < plane_z)) {
    return false;  // parallel, pointing up, or the camera is not above the plane
  }
  h.t = (plane_z - g.o[2]) / h.dz;
  h.x = g.o[0] + h.t * h.dx;
  h.y = g.o[1] + h.t * h.dy;
  return true;
}

// ---- MT-1 ----------------------------------------------------------------------------------

struct MoireShader {
  struct Light {
    double cx, cy, r, r2, inv_r;
    double ux, uy, kappa;  // hotspot: exp(kappa·(q·u)/r) tilt, normalised to mean 1
    float scale;           // brightness / normalisation
  };
  struct Window {
    double x0, x1, y0, y1;
    int axis;  // 0: s = x, 1: s = y
    double inv_lambda, s0, delta;
  };

  FrameGeometry g{};
  double half = 0.13;
  double n2 = 1, n2m1 = 0, gap = 0;
  std::array<Light, 5> lights{};
  std::array<Window, 4> windows{};
  int window_count = 0;
  std::span<const std::array<Vec2, 4>> occluders;
  const TextureTile* texture = nullptr;
  double backlight = kBacklight;
  double gradient_per_m = 0;
  RulingOptics optics;

  Rgb operator()(const Ray& r, const Ray& ru, const Ray& rv) const noexcept {
    PlaneHit h;
    if (!hit_plane(g, r.x, r.y, 0.0, h)) {
      return {};
    }
    for (const auto& q : occluders) {
      if (polygon_contains(q, h.x, h.y)) {
        return {kBoardOccluder, kBoardOccluder, kBoardOccluder};
      }
    }
    if (std::fabs(h.x) > half || std::fabs(h.y) > half) {
      const float v = kFloorGrey * (0.5f + texture->sample(h.x, h.y));
      return {v, v, v};
    }
    for (const Light& l : lights) {
      const double qx = h.x - l.cx, qy = h.y - l.cy;
      if (std::fabs(qx) < l.r && qx * qx + qy * qy < l.r2) {
        float s = l.scale;
        if (l.kappa != 0.0) {
          s *= static_cast<float>(det::exp(l.kappa * (qx * l.ux + qy * l.uy) * l.inv_r));
        }
        return {kLightRgb.r * s, kLightRgb.g * s, kLightRgb.b * s};
      }
    }
    for (int i = 0; i < window_count; ++i) {
      const Window& w = windows[static_cast<std::size_t>(i)];
      if (h.x < w.x0 || h.x > w.x1 || h.y < w.y0 || h.y > w.y1) {
        continue;
      }
      return window_radiance(w, h, r, ru, rv);
    }
    return {kBoardBlack, kBoardBlack, kBoardBlack};
  }

  Rgb window_radiance(const Window& w, const PlaneHit& h, const Ray& r, Ray ru,
                      Ray rv) const noexcept {
    if (std::isnan(ru.x)) {
      ru = r;
    }
    if (std::isnan(rv.x)) {
      rv = r;
    }
    // Exact Snell: the ray's lateral advance through the gap is gap·d⊥/sqrt(n²dz² + (n²−1)|d⊥|²).
    const double dperp2 = h.dx * h.dx + h.dy * h.dy;
    const double denom = std::sqrt(n2 * h.dz * h.dz + n2m1 * dperp2);
    const int k = w.axis;
    const double ds = k == 0 ? h.dx : h.dy;
    const double s = k == 0 ? h.x : h.y;
    const double shift = gap * ds / denom;
    const double phi = (shift - w.delta) * w.inv_lambda;
    const double u = (s - w.s0) * w.inv_lambda;
    // Footprint along s: ∂s/∂(xn, yn) of the plane hit, times the tabulated ray steps.
    const double rz_dz = 1.0 / h.dz;
    const double dsx = h.t * (g.R[3 * k + 0] - g.R[6] * ds * rz_dz);
    const double dsy = h.t * (g.R[3 * k + 1] - g.R[7] * ds * rz_dz);
    const double a = std::fabs(dsx * double(ru.x - r.x) + dsy * double(ru.y - r.y)) * w.inv_lambda;
    const double b = std::fabs(dsx * double(rv.x - r.x) + dsy * double(rv.y - r.y)) * w.inv_lambda;
    const double trans = ruling_pair_filtered(u, phi, a, b, optics);
    const double light = backlight * (1.0 + gradient_per_m * h.x) * trans;
    const float v = static_cast<float>(light);
    return {v, v, v};
  }
};

// ---- H-1 -----------------------------------------------------------------------------------

struct ClutterShape {
  double cx, cy, bound_r2;
  bool disc;
  double r2;              // disc
  double ca, sa, hx, hy;  // rectangle: rotation and half sizes
  float radiance;
};

struct HShader {
  FrameGeometry g{};
  // The H: |x| <= L; uprights |y| in [I, W]; crossbar |x| <= C, |y| < I. Ring r² in [rin², rout²].
  double L = 0, W = 0, I = 0, C = 0, rin2 = 0, rout2 = 0;
  bool draw_marker = true, draw_ring = true;
  float marker = 0.8f, deck = 0.02f, occluder = 0.1f;
  double wear = 0;
  const TextureTile* texture = nullptr;
  std::span<const std::vector<Vec2>> occluders;
  std::span<const AxisBox> occluder_bounds;  // per occluder, in its own plane
  double occluder_z = 0;
  std::span<const ClutterShape> clutter;

  bool in_marker(double x, double y) const noexcept {
    if (draw_marker && std::fabs(x) <= L) {
      const double ay = std::fabs(y);
      if ((ay >= I && ay <= W) || (std::fabs(x) <= C && ay < I)) {
        return true;
      }
    }
    if (draw_ring) {
      const double r2 = x * x + y * y;
      if (r2 >= rin2 && r2 <= rout2) {
        return true;
      }
    }
    return false;
  }

  Rgb operator()(const Ray& r, const Ray&, const Ray&) const noexcept {
    if (!occluders.empty()) {
      PlaneHit ho;
      if (hit_plane(g, r.x, r.y, occluder_z, ho)) {
        for (std::size_t i = 0; i < occluders.size(); ++i) {
          const AxisBox& b = occluder_bounds[i];
          if (ho.x >= b.x0 && ho.x <= b.x1 && ho.y >= b.y0 && ho.y <= b.y1 &&
              polygon_contains(occluders[i], ho.x, ho.y)) {
            const float v = occluder * (0.85f + 0.3f * texture->sample(ho.x * 2.0, ho.y * 2.0));
            return {v, v, v};
          }
        }
      }
    }
    PlaneHit h;
    if (!hit_plane(g, r.x, r.y, 0.0, h)) {
      return {};
    }
    float v = 0;
    if (in_marker(h.x, h.y)) {
      v = marker * (0.94f + 0.12f * texture->sample(h.x + 1.31, h.y - 0.77));
      if (wear > 0) {
        // Worn patches where a finer copy of the texture is high: the deck shows through.
        const float t = texture->sample(h.x * 3.1 + 1.7, h.y * 3.1 - 2.3);
        float worn = (t - 0.35f) * 2.5f;
        worn = worn < 0.0f ? 0.0f : (worn > 1.0f ? 1.0f : worn);
        v += static_cast<float>(wear) * worn * worn * 0.8f * (deck - v);
      }
    } else {
      v = deck * (0.6f + 0.8f * texture->sample(h.x, h.y));
      for (const ClutterShape& c : clutter) {
        const double qx = h.x - c.cx, qy = h.y - c.cy;
        const double q2 = qx * qx + qy * qy;
        if (q2 > c.bound_r2) {
          continue;
        }
        bool hit = false;
        if (c.disc) {
          hit = q2 <= c.r2;
        } else {
          const double lx = c.ca * qx + c.sa * qy, ly = -c.sa * qx + c.ca * qy;
          hit = std::fabs(lx) <= c.hx && std::fabs(ly) <= c.hy;
        }
        if (hit) {
          v = c.radiance;
          break;
        }
      }
    }
    return {v, v, v};
  }
};

}  // namespace deckhand::render
