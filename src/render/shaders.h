#pragma once
// Radiance of the two reference scenes (internal to the renderer). A shader is set up once per
// time sample (camera pose, scene options) and used by the rasteriser's inner loop, so
// everything here is inline and allocation-free. The rasteriser asks it three things:
//   classify(ray, sample):   where a sub-pixel ray lands (a region id, −1 for nothing);
//   shade_sub(sample, ...):  one sub-pixel's radiance, for pixels that straddle regions;
//   shade_pixel(samples, S): a whole pixel at once when all its S×S sub-pixels share a region
//                            that allows it (interiors: plain surfaces are evaluated at the
//                            pixel's centre, the moiré windows integrate the ruling analytically
//                            over the whole pixel footprint).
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
// Red LED behind a diffuser, at half scale so a hotspot of twice the mean (a centroid offset of
// ~0.2 of the radius) still fits below full scale.
inline constexpr Rgb kLightRgb{0.45f, 0.04f, 0.03f};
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

// The plane displacement of one sub-pixel step along the image's u and v at a hit, from the
// neighbouring tabulated rays and the derivative of the ray/plane intersection:
// ∂P/∂xn = t·(R_c0 − (R_20/dz)·d), ∂P/∂yn = t·(R_c1 − (R_21/dz)·d).
inline void plane_footprint(const FrameGeometry& g, const PlaneHit& h, const Ray& r, Ray ru, Ray rv,
                            double eu[2], double ev[2]) noexcept {
  if (std::isnan(ru.x)) {
    ru = r;
  }
  if (std::isnan(rv.x)) {
    rv = r;
  }
  const double iz = 1.0 / h.dz;
  const double px_x = h.t * (g.R[0] - g.R[6] * h.dx * iz),
               py_x = h.t * (g.R[3] - g.R[6] * h.dy * iz);
  const double px_y = h.t * (g.R[1] - g.R[7] * h.dx * iz),
               py_y = h.t * (g.R[4] - g.R[7] * h.dy * iz);
  const double dux = static_cast<double>(ru.x - r.x), duy = static_cast<double>(ru.y - r.y);
  const double dvx = static_cast<double>(rv.x - r.x), dvy = static_cast<double>(rv.y - r.y);
  eu[0] = px_x * dux + px_y * duy;
  eu[1] = py_x * dux + py_y * duy;
  ev[0] = px_x * dvx + px_y * dvy;
  ev[1] = py_x * dvx + py_y * dvy;
}

// Fraction of a sub-pixel footprint on the inside of a straight edge whose signed distance
// (positive outside) from the footprint's centre is sd. Along the edge normal the footprint is
// the sum of two uniform spreads of widths alpha and beta: a trapezoidal density, whose CDF
// this is. Exact for a straight edge, and unbiased: the 50 % point is the edge itself, where
// point-sampled sub-pixels would round an edge aligned with the pixel grid to the sub-pixel.
inline double edge_coverage(double sd, double alpha, double beta) noexcept {
  if (alpha < beta) {
    const double t = alpha;
    alpha = beta;
    beta = t;
  }
  const double t = -sd;  // inside where the offset along the outward normal is below -sd
  const double outer = 0.5 * (alpha + beta), inner = 0.5 * (alpha - beta);
  if (t <= -outer) {
    return 0.0;
  }
  if (t >= outer) {
    return 1.0;
  }
  if (beta < 1e-12 * alpha || beta == 0.0) {
    return 0.5 + t / alpha;
  }
  const double at = std::fabs(t);
  double upper = 0;  // F(|t|)
  if (at <= inner) {
    upper = 0.5 + at / alpha;
  } else {
    const double e = outer - at;
    upper = 1.0 - e * e / (2.0 * alpha * beta);
  }
  return t >= 0 ? upper : 1.0 - upper;
}

// One sub-pixel's landing: the hit and its region (scene specific; −1: nothing, black).
struct Sample {
  PlaneHit h;
  int region;
  double sd, nx, ny;  // H scene: signed distance to the marker outline and the normal there
};

// Mean of the sub-pixel hits (the pixel centre's hit to second order in the sub-pixel offset)
// and the pixel's footprint on the plane along the image's u and v, for S >= 2.
inline void pixel_footprint(const Sample* s, int S, double& cx, double& cy, double eu[2],
                            double ev[2]) noexcept {
  cx = cy = 0;
  double du[2] = {0, 0}, dv[2] = {0, 0};
  for (int j = 0; j < S; ++j) {
    for (int i = 0; i < S; ++i) {
      const PlaneHit& h = s[j * S + i].h;
      cx += h.x;
      cy += h.y;
    }
    const PlaneHit& a = s[j * S].h;
    const PlaneHit& b = s[j * S + S - 1].h;
    du[0] += b.x - a.x;
    du[1] += b.y - a.y;
  }
  for (int i = 0; i < S; ++i) {
    const PlaneHit& a = s[i].h;
    const PlaneHit& b = s[(S - 1) * S + i].h;
    dv[0] += b.x - a.x;
    dv[1] += b.y - a.y;
  }
  const double n = static_cast<double>(S * S);
  cx /= n;
  cy /= n;
  // The outer sub-pixel centres are (S − 1)/S of a pixel apart.
  const double k = 1.0 / (S - 1);
  eu[0] = du[0] * k;
  eu[1] = du[1] * k;
  ev[0] = dv[0] * k;
  ev[1] = dv[1] * k;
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
  // Regions.
  static constexpr int kFloor = 0, kBoard = 1, kOccluder = 2, kLight = 10, kWindow = 20;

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
  RulingOptics optics;        // per sub-pixel (footprint of one sub-pixel step)
  RulingOptics pixel_optics;  // per pixel (footprint of the whole pixel)
  Rgb light_rgb = kLightRgb;  // the lights' colour (a nested cell's are blue: nested_shaders.h)

  bool classify(const Ray& r, Sample& s) const noexcept {
    if (!hit_plane(g, r.x, r.y, 0.0, s.h)) {
      s.region = -1;
      return false;
    }
    const double x = s.h.x, y = s.h.y;
    for (const auto& q : occluders) {
      if (polygon_contains(q, x, y)) {
        s.region = kOccluder;
        return true;
      }
    }
    if (std::fabs(x) > half || std::fabs(y) > half) {
      s.region = kFloor;
      return true;
    }
    for (int i = 0; i < 5; ++i) {
      const Light& l = lights[static_cast<std::size_t>(i)];
      const double qx = x - l.cx, qy = y - l.cy;
      if (std::fabs(qx) < l.r && qx * qx + qy * qy < l.r2) {
        s.region = kLight + i;
        return true;
      }
    }
    for (int i = 0; i < window_count; ++i) {
      const Window& w = windows[static_cast<std::size_t>(i)];
      if (x >= w.x0 && x <= w.x1 && y >= w.y0 && y <= w.y1) {
        s.region = kWindow + i;
        return true;
      }
    }
    s.region = kBoard;
    return true;
  }

  static bool uniform(int region) noexcept { return region >= 0; }

  // Fast path: true when every point within rho of the hit lies in the same region (then the
  // rasteriser shades the pixel once from its centre). Conservative: near any boundary, false.
  bool interior(const PlaneHit& h, double rho, int& region) const noexcept {
    const double x = h.x, y = h.y;
    for (const auto& q : occluders) {
      double x0 = q[0].x(), x1 = x0, y0 = q[0].y(), y1 = y0;
      for (const Vec2& v : q) {
        x0 = std::min(x0, v.x());
        x1 = std::max(x1, v.x());
        y0 = std::min(y0, v.y());
        y1 = std::max(y1, v.y());
      }
      if (x > x0 - rho && x < x1 + rho && y > y0 - rho && y < y1 + rho) {
        return false;
      }
    }
    const double m = std::max(std::fabs(x), std::fabs(y));
    if (m > half + rho) {  // the Chebyshev distance bounds the Euclidean one from below
      region = kFloor;
      return true;
    }
    if (m > half - rho) {
      return false;
    }
    for (int i = 0; i < 5; ++i) {
      const Light& l = lights[static_cast<std::size_t>(i)];
      const double qx = x - l.cx, qy = y - l.cy;
      const double q2 = qx * qx + qy * qy;
      const double lo = l.r - rho, hi = l.r + rho;
      if (q2 < hi * hi) {
        if (lo > 0 && q2 < lo * lo) {
          region = kLight + i;
          return true;
        }
        return false;
      }
    }
    for (int i = 0; i < window_count; ++i) {
      const Window& w = windows[static_cast<std::size_t>(i)];
      const double out = std::max(std::max(w.x0 - x, x - w.x1), std::max(w.y0 - y, y - w.y1));
      if (out > rho) {
        continue;  // clear of this window
      }
      if (out < -rho) {
        region = kWindow + i;
        return true;
      }
      return false;
    }
    region = kBoard;
    return true;
  }

  // A pixel shaded from its centre's hit, with its footprint vectors eu, ev on the plane.
  Rgb shade_centre(int region, const PlaneHit& h, const double eu[2],
                   const double ev[2]) const noexcept {
    if (region == kFloor) {
      return grey(kFloorGrey * (0.5f + texture->sample(h.x, h.y)));
    }
    if (region == kBoard) {
      return grey(kBoardBlack);
    }
    if (region >= kWindow) {
      return window_radiance(windows[static_cast<std::size_t>(region - kWindow)], h, eu, ev,
                             pixel_optics);
    }
    return light_at(region - kLight, h.x, h.y);
  }

  Rgb light_at(int i, double x, double y) const noexcept {
    const Light& l = lights[static_cast<std::size_t>(i)];
    float s = l.scale;
    if (l.kappa != 0.0) {
      s *=
          static_cast<float>(det::exp(l.kappa * ((x - l.cx) * l.ux + (y - l.cy) * l.uy) * l.inv_r));
    }
    return {light_rgb.r * s, light_rgb.g * s, light_rgb.b * s};
  }

  static Rgb grey(float v) noexcept { return {v, v, v}; }

  Rgb shade_sub(const Sample& s, const Ray& r, Ray ru, Ray rv) const noexcept {
    switch (s.region) {
      case kFloor: return grey(kFloorGrey * (0.5f + texture->sample(s.h.x, s.h.y)));
      case kBoard: return grey(kBoardBlack);
      case kOccluder: return grey(kBoardOccluder);
      default: break;
    }
    if (s.region >= kWindow) {
      if (std::isnan(ru.x)) {
        ru = r;
      }
      if (std::isnan(rv.x)) {
        rv = r;
      }
      double eu[2], ev[2];
      plane_footprint(g, s.h, r, ru, rv, eu, ev);
      return window_radiance(windows[static_cast<std::size_t>(s.region - kWindow)], s.h, eu, ev,
                             optics);
    }
    if (s.region >= kLight) {
      return light_at(s.region - kLight, s.h.x, s.h.y);
    }
    return {};
  }

  Rgb shade_pixel(const Sample* s, int S) const noexcept {
    const int region = s[0].region;
    switch (region) {
      case kBoard: return grey(kBoardBlack);
      case kOccluder: return grey(kBoardOccluder);
      default: break;
    }
    double cx = 0, cy = 0, eu[2], ev[2];
    pixel_footprint(s, S, cx, cy, eu, ev);
    if (region == kFloor) {
      return grey(kFloorGrey * (0.5f + texture->sample(cx, cy)));
    }
    if (region >= kWindow) {
      // The ray through the pixel centre: mean of the sub-pixel directions.
      PlaneHit c{};
      const int n = S * S;
      for (int k = 0; k < n; ++k) {
        c.dx += s[k].h.dx;
        c.dy += s[k].h.dy;
        c.dz += s[k].h.dz;
        c.t += s[k].h.t;
      }
      c.dx /= n;
      c.dy /= n;
      c.dz /= n;
      c.t /= n;
      c.x = cx;
      c.y = cy;
      return window_radiance(windows[static_cast<std::size_t>(region - kWindow)], c, eu, ev,
                             pixel_optics);
    }
    return light_at(region - kLight, cx, cy);
  }

  // The backlight through both rulings over a footprint with plane vectors eu, ev.
  Rgb window_radiance(const Window& w, const PlaneHit& h, const double eu[2], const double ev[2],
                      const RulingOptics& o) const noexcept {
    // Exact Snell: the ray's lateral advance through the gap is gap·d⊥/sqrt(n²dz² + (n²−1)|d⊥|²).
    const double dperp2 = h.dx * h.dx + h.dy * h.dy;
    const double denom = std::sqrt(n2 * h.dz * h.dz + n2m1 * dperp2);
    const int k = w.axis;
    const double ds = k == 0 ? h.dx : h.dy;
    const double s = k == 0 ? h.x : h.y;
    const double shift = gap * ds / denom;
    const double phi = (shift - w.delta) * w.inv_lambda;
    const double u = (s - w.s0) * w.inv_lambda;
    const double a = std::fabs(eu[k]) * w.inv_lambda;
    const double b = std::fabs(ev[k]) * w.inv_lambda;
    const double trans = ruling_pair_filtered(u, phi, a, b, o);
    return grey(static_cast<float>(backlight * (1.0 + gradient_per_m * h.x) * trans));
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
  // The H: |x| <= L; uprights |y| in [I, W]; crossbar |x| <= C, |y| < I. Ring between rin and
  // rout.
  double L = 0, W = 0, I = 0, C = 0, rin = 0, rout = 0;
  bool draw_marker = true, draw_ring = true;
  float marker = 0.8f, deck = 0.02f, occluder = 0.1f;
  double wear = 0;
  // Sub-pixels within `band` of the marker's outline get analytic edge coverage.
  double band = 0.01, reach2 = 0;
  const TextureTile* texture = nullptr;
  std::span<const std::vector<Vec2>> occluders;
  std::span<const AxisBox> occluder_bounds;  // per occluder, in its own plane
  double occluder_z = 0;
  std::span<const ClutterShape> clutter;
  // Regions.
  static constexpr int kPaint = 0, kEdge = 1, kDeck = 2, kClutter = 100, kOccluder = 1000;

  bool in_h(double x, double y) const noexcept {
    if (std::fabs(x) > L) {
      return false;
    }
    const double ay = std::fabs(y);
    return (ay >= I && ay <= W) || (std::fabs(x) <= C && ay < I);
  }

  // Distance from (ax, ay) >= 0 to an axis-aligned segment.
  static double seg_dist2(double ax, double ay, double x0, double y0, double x1, double y1,
                          double& nx, double& ny, double best) noexcept {
    const double cx = ax < x0 ? x0 : (ax > x1 ? x1 : ax);
    const double cy = ay < y0 ? y0 : (ay > y1 ? y1 : ay);
    const double d2 = (ax - cx) * (ax - cx) + (ay - cy) * (ay - cy);
    if (d2 < best) {
      // Normal of the segment (horizontal or vertical); orientation does not matter.
      nx = x0 == x1 ? 1.0 : 0.0;
      ny = x0 == x1 ? 0.0 : 1.0;
      return d2;
    }
    return best;
  }

  // Signed distance (positive outside) from (x, y) to the marker's outline (H ∪ ring: disjoint,
  // so the nearer of the two is exact) and the outline's normal there. The H is symmetric in x
  // and y: in the first quadrant its outline is the top edge, the upright's end, the inner edge
  // and the crossbar's end.
  double marker_distance(double x, double y, double& nx, double& ny) const noexcept {
    double best = 1e300;
    if (draw_marker) {
      const double ax = std::fabs(x), ay = std::fabs(y);
      double d2 = 1e300;
      d2 = seg_dist2(ax, ay, 0, W, L, W, nx, ny, d2);
      d2 = seg_dist2(ax, ay, L, I, L, W, nx, ny, d2);
      d2 = seg_dist2(ax, ay, C, I, L, I, nx, ny, d2);
      d2 = seg_dist2(ax, ay, C, 0, C, I, nx, ny, d2);
      best = std::sqrt(d2);
      best = in_h(x, y) ? -best : best;
    }
    if (draw_ring) {
      const double r = std::sqrt(x * x + y * y);
      const double mid = 0.5 * (rin + rout), half = 0.5 * (rout - rin);
      const double sd = std::fabs(r - mid) - half;
      if (sd < best && r > 0) {
        best = sd;
        nx = x / r;
        ny = y / r;
      }
    }
    return best;
  }

  float paint_at(double x, double y) const noexcept {
    float v = marker * (0.94f + 0.12f * texture->sample(x + 1.31, y - 0.77));
    if (wear > 0) {
      // Worn patches where a finer copy of the texture is high: the deck shows through.
      const float t = texture->sample(x * 3.1 + 1.7, y * 3.1 - 2.3);
      float worn = (t - 0.35f) * 2.5f;
      worn = worn < 0.0f ? 0.0f : (worn > 1.0f ? 1.0f : worn);
      v += static_cast<float>(wear) * worn * worn * 0.8f * (deck - v);
    }
    return v;
  }

  int clutter_at(double x, double y) const noexcept {
    for (std::size_t i = 0; i < clutter.size(); ++i) {
      const ClutterShape& c = clutter[i];
      const double qx = x - c.cx, qy = y - c.cy;
      const double q2 = qx * qx + qy * qy;
      if (q2 > c.bound_r2) {
        continue;
      }
      if (c.disc) {
        if (q2 <= c.r2) {
          return static_cast<int>(i);
        }
      } else {
        const double lx = c.ca * qx + c.sa * qy, ly = -c.sa * qx + c.ca * qy;
        if (std::fabs(lx) <= c.hx && std::fabs(ly) <= c.hy) {
          return static_cast<int>(i);
        }
      }
    }
    return -1;
  }

  float deck_at(double x, double y) const noexcept {
    return deck * (0.6f + 0.8f * texture->sample(x, y));
  }
  float deck_or_clutter(double x, double y) const noexcept {
    const int c = clutter_at(x, y);
    return c >= 0 ? clutter[static_cast<std::size_t>(c)].radiance : deck_at(x, y);
  }
  float occluder_at(double x, double y) const noexcept {
    return occluder * (0.85f + 0.3f * texture->sample(x * 2.0, y * 2.0));
  }

  bool classify(const Ray& r, Sample& s) const noexcept {
    if (!occluders.empty() && hit_plane(g, r.x, r.y, occluder_z, s.h)) {
      for (std::size_t i = 0; i < occluders.size(); ++i) {
        const AxisBox& b = occluder_bounds[i];
        if (s.h.x >= b.x0 && s.h.x <= b.x1 && s.h.y >= b.y0 && s.h.y <= b.y1 &&
            polygon_contains(occluders[i], s.h.x, s.h.y)) {
          s.region = kOccluder + static_cast<int>(i);
          return true;
        }
      }
    }
    if (!hit_plane(g, r.x, r.y, 0.0, s.h)) {
      s.region = -1;
      return false;
    }
    if ((draw_marker || draw_ring) && s.h.x * s.h.x + s.h.y * s.h.y < reach2) {
      s.sd = marker_distance(s.h.x, s.h.y, s.nx, s.ny);
      if (s.sd <= -band) {
        s.region = kPaint;
        return true;
      }
      if (s.sd < band) {
        s.region = kEdge;
        return true;
      }
    }
    const int c = clutter_at(s.h.x, s.h.y);
    s.region = c >= 0 ? kClutter + c : kDeck;
    return true;
  }

  static bool uniform(int region) noexcept { return region >= 0 && region != kEdge; }

  // Fast path, as MoireShader::interior: no occluder, clutter shape or marker edge within rho.
  bool interior(const PlaneHit& h, double rho, int& region) const noexcept {
    if (!occluders.empty()) {
      // Occluders are shaded sub-pixel by sub-pixel; their plane's hit is near the deck's.
      return false;
    }
    for (const ClutterShape& c : clutter) {
      const double qx = h.x - c.cx, qy = h.y - c.cy;
      const double reach_c = std::sqrt(c.bound_r2) + rho;
      if (qx * qx + qy * qy < reach_c * reach_c) {
        return false;
      }
    }
    if ((draw_marker || draw_ring) && h.x * h.x + h.y * h.y < reach2) {
      double nx = 0, ny = 0;
      const double sd = marker_distance(h.x, h.y, nx, ny);
      if (std::fabs(sd) <= rho) {
        return false;
      }
      region = sd < 0 ? kPaint : kDeck;
      return true;
    }
    region = kDeck;
    return true;
  }

  Rgb shade_centre(int region, const PlaneHit& h, const double*, const double*) const noexcept {
    return grey(region == kPaint ? paint_at(h.x, h.y) : deck_at(h.x, h.y));
  }

  static Rgb grey(float v) noexcept { return {v, v, v}; }

  Rgb shade_sub(const Sample& s, const Ray& r, const Ray& ru, const Ray& rv) const noexcept {
    if (s.region >= kOccluder) {
      return grey(occluder_at(s.h.x, s.h.y));
    }
    if (s.region >= kClutter) {
      return grey(clutter[static_cast<std::size_t>(s.region - kClutter)].radiance);
    }
    if (s.region == kPaint) {
      return grey(paint_at(s.h.x, s.h.y));
    }
    if (s.region == kDeck) {
      return grey(deck_at(s.h.x, s.h.y));
    }
    // Within `band` of the outline: analytic coverage of the sub-pixel's footprint.
    double eu[2], ev[2];
    plane_footprint(g, s.h, r, ru, rv, eu, ev);
    const double cover = edge_coverage(s.sd, std::fabs(s.nx * eu[0] + s.ny * eu[1]),
                                       std::fabs(s.nx * ev[0] + s.ny * ev[1]));
    if (cover >= 1.0) {
      return grey(paint_at(s.h.x, s.h.y));
    }
    if (cover <= 0.0) {
      return grey(deck_or_clutter(s.h.x, s.h.y));
    }
    const float c = static_cast<float>(cover);
    return grey(c * paint_at(s.h.x, s.h.y) + (1.0f - c) * deck_or_clutter(s.h.x, s.h.y));
  }

  Rgb shade_pixel(const Sample* s, int S) const noexcept {
    const int region = s[0].region;
    if (region >= kClutter && region < kOccluder) {
      return grey(clutter[static_cast<std::size_t>(region - kClutter)].radiance);
    }
    double cx = 0, cy = 0, eu[2], ev[2];
    pixel_footprint(s, S, cx, cy, eu, ev);
    if (region >= kOccluder) {
      return grey(occluder_at(cx, cy));
    }
    return grey(region == kPaint ? paint_at(cx, cy) : deck_at(cx, cy));
  }
};

}  // namespace deckhand::render
