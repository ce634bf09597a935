#pragma once
// Radiance of the nested targets (issue 20; SPEC §8 MT-1N, §9 H-1N), internal to the renderer:
// the outer target's shader (shaders.h) with the inner marker drawn where the outer is plain.
// Header-only and allocation-free like shaders.h, with the same interface (classify, uniform,
// interior, shade_centre, shade_sub, shade_pixel), so any rasteriser that draws MoireShader and
// HShader draws these too (the full renderer does; a faster loop renderer can, the same way:
// build the outer shader as usual, then `nested_moire_shader(outer, inner_marker)` or
// `nested_h_shader(outer, inner_marker)`, and rasterise that).
//
//   MT-1N  the inner cell (its own lights, windows, gap, index, light colour) is a MoireShader
//          in the inner frame I; where the outer's region is its opaque board and the inner's
//          is a light or a window, the inner shades (region ids offset by kInner).
//   H-1N   the inner H is ink (the outer's deck radiance: dark on the white paint) painted on
//          the outer H's paint; sub-pixels within the inner's band get its analytic edge
//          coverage, composited under the outer's own edge coverage.
//
// Value types holding spans into the request; valid for one render_into() call; reentrant.
#include <algorithm>
#include <cmath>

#include "render/shader_setup.h"
#include "render/shaders.h"
#include "targets/target_file.h"

namespace deckhand::render {

// Blue LED behind a diffuser (a nested cell's lights), at half scale like kLightRgb.
inline constexpr Rgb kBlueLightRgb{0.03f, 0.05f, 0.45f};

inline Rgb light_rgb_for(LightColour c) noexcept {
  return c == LightColour::kBlue ? kBlueLightRgb : kLightRgb;
}

// T → I for plane points, directions and footprint vectors: p_I = R_IT (p_T − t), R_TI = Rz(yaw).
struct InnerFrame {
  double c = 1, s = 0, tx = 0, ty = 0;

  static InnerFrame of(const InnerMarker& in) noexcept {
    InnerFrame f;
    f.c = in.target_from_inner.R(0, 0);
    f.s = in.target_from_inner.R(1, 0);
    f.tx = in.target_from_inner.p.x();
    f.ty = in.target_from_inner.p.y();
    return f;
  }
  void point(double x, double y, double& xi, double& yi) const noexcept {
    const double qx = x - tx, qy = y - ty;
    xi = c * qx + s * qy;
    yi = -s * qx + c * qy;
  }
  void vec(const double v[2], double out[2]) const noexcept {
    out[0] = c * v[0] + s * v[1];
    out[1] = -s * v[0] + c * v[1];
  }
  PlaneHit hit(const PlaneHit& h) const noexcept {
    PlaneHit o = h;
    point(h.x, h.y, o.x, o.y);
    o.dx = c * h.dx + s * h.dy;
    o.dy = -s * h.dx + c * h.dy;
    return o;
  }
  // The camera in I: R_IC = R_IT·R_TC (row-major), o_I = R_IT (o − t).
  FrameGeometry geometry(const FrameGeometry& g) const noexcept {
    FrameGeometry o = g;
    for (int j = 0; j < 3; ++j) {
      o.R[j] = c * g.R[j] + s * g.R[3 + j];
      o.R[3 + j] = -s * g.R[j] + c * g.R[3 + j];
    }
    point(g.o[0], g.o[1], o.o[0], o.o[1]);
    return o;
  }
};

// ---- MT-1N -----------------------------------------------------------------------------------

struct NestedMoireShader {
  static constexpr int kInner = 1000;  // region ids of the inner cell's lights and windows
  MoireShader outer, inner;
  InnerFrame f;

  bool classify(const Ray& r, Sample& s) const noexcept {
    if (!outer.classify(r, s)) {
      return false;
    }
    if (s.region != MoireShader::kBoard) {
      return true;
    }
    Sample si;
    if (!inner.classify(r, si) || si.region == MoireShader::kFloor ||
        si.region == MoireShader::kBoard) {
      return true;  // the outer's opaque board (the inner's board is the same black)
    }
    s = si;
    s.region += kInner;
    return true;
  }

  static bool uniform(int region) noexcept { return region >= 0; }

  bool interior(const PlaneHit& h, double rho, int& region) const noexcept {
    if (!outer.interior(h, rho, region)) {
      return false;
    }
    if (region != MoireShader::kBoard) {
      return true;
    }
    int ri = 0;
    if (!inner.interior(f.hit(h), rho, ri)) {
      return false;
    }
    region =
        ri == MoireShader::kFloor || ri == MoireShader::kBoard ? MoireShader::kBoard : ri + kInner;
    return true;
  }

  Rgb shade_centre(int region, const PlaneHit& h, const double eu[2],
                   const double ev[2]) const noexcept {
    if (region < kInner) {
      return outer.shade_centre(region, h, eu, ev);
    }
    double eui[2], evi[2];
    f.vec(eu, eui);
    f.vec(ev, evi);
    return inner.shade_centre(region - kInner, f.hit(h), eui, evi);
  }

  Rgb shade_sub(const Sample& s, const Ray& r, Ray ru, Ray rv) const noexcept {
    if (s.region < kInner) {
      return outer.shade_sub(s, r, ru, rv);
    }
    Sample si = s;  // its hit is already the inner frame's (classify)
    si.region -= kInner;
    return inner.shade_sub(si, r, ru, rv);
  }

  Rgb shade_pixel(const Sample* s, int S) const noexcept {
    if (s[0].region < kInner) {
      return outer.shade_pixel(s, S);
    }
    Sample si[64];
    for (int k = 0; k < S * S; ++k) {
      si[k] = s[k];
      si[k].region -= kInner;
    }
    return inner.shade_pixel(si, S);
  }
};

// The outer shader with the inner cell added: its geometry, gap, index, lights (their colour,
// no hotspot) and windows; the optics, backlight and sensor-side settings are the outer's.
inline NestedMoireShader nested_moire_shader(const MoireShader& outer,
                                             const InnerMarker& in) noexcept {
  const MoireTarget& m = std::get<MoireTarget>(in.target);
  NestedMoireShader n;
  n.outer = outer;
  n.f = InnerFrame::of(in);
  MoireShader& s = n.inner;
  s = outer;
  s.g = n.f.geometry(outer.g);
  set_moire_cell(m, s);
  for (std::size_t i = 0; i < 5; ++i) {
    const MoireLight& l = m.lights[i];
    s.lights[i] = {l.position_m.x(),
                   l.position_m.y(),
                   l.radius_m,
                   l.radius_m * l.radius_m,
                   1.0 / l.radius_m,
                   0.0,
                   0.0,
                   0.0,
                   1.0f};
  }
  s.occluders = {};  // the outer's classify handles them first
  s.light_rgb = light_rgb_for(m.light_colour);
  return n;
}

// ---- H-1N ------------------------------------------------------------------------------------

struct NestedHShader {
  static constexpr int kInk = 5000;      // inside the inner H's ink, on the outer's paint
  static constexpr int kInkEdge = 5001;  // within the inner H's band
  HShader outer;
  HShader inner;  // geometry only: marker_distance() in I
  InnerFrame f;
  float ink = 0.02f;
  double inner_reach2 = 0;  // (inner's circumradius + its band)², in I

  float ink_at(double x, double y) const noexcept {
    return ink * (0.94f + 0.12f * outer.texture->sample(x - 0.53, y + 1.91));
  }
  // The inner H's signed distance (positive outside) and its normal, in T.
  double inner_distance(double x, double y, double& nx, double& ny) const noexcept {
    double xi = 0, yi = 0;
    f.point(x, y, xi, yi);
    if (xi * xi + yi * yi >= inner_reach2) {
      nx = 1;
      ny = 0;
      return 1e300;
    }
    double nxi = 0, nyi = 0;
    const double sd = inner.marker_distance(xi, yi, nxi, nyi);
    nx = f.c * nxi - f.s * nyi;  // back to T: R_TI n_I
    ny = f.s * nxi + f.c * nyi;
    return sd;
  }

  bool classify(const Ray& r, Sample& s) const noexcept {
    if (!outer.classify(r, s)) {
      return false;
    }
    if (s.region != HShader::kPaint && s.region != HShader::kEdge) {
      return true;
    }
    double nx = 0, ny = 0;
    const double sd = inner_distance(s.h.x, s.h.y, nx, ny);
    if (sd <= -inner.band && s.region == HShader::kPaint) {
      s.region = kInk;
    } else if (sd < inner.band) {
      s.region = kInkEdge;  // s.sd, s.nx, s.ny stay the outer's (classify set them)
    }
    return true;
  }

  static bool uniform(int region) noexcept {
    return region >= 0 && region != HShader::kEdge && region != kInkEdge;
  }

  bool interior(const PlaneHit& h, double rho, int& region) const noexcept {
    if (!outer.interior(h, rho, region)) {
      return false;
    }
    if (region != HShader::kPaint) {
      return true;
    }
    double nx = 0, ny = 0;
    const double sd = inner_distance(h.x, h.y, nx, ny);
    if (std::fabs(sd) <= rho) {
      return false;
    }
    if (sd < 0) {
      region = kInk;
    }
    return true;
  }

  Rgb shade_centre(int region, const PlaneHit& h, const double* eu,
                   const double* ev) const noexcept {
    if (region == kInk) {
      return HShader::grey(ink_at(h.x, h.y));
    }
    return outer.shade_centre(region, h, eu, ev);
  }

  Rgb shade_sub(const Sample& s, const Ray& r, const Ray& ru, const Ray& rv) const noexcept {
    if (s.region == kInk) {
      return HShader::grey(ink_at(s.h.x, s.h.y));
    }
    if (s.region != kInkEdge) {
      return outer.shade_sub(s, r, ru, rv);
    }
    double eu[2], ev[2];
    plane_footprint(outer.g, s.h, r, ru, rv, eu, ev);
    double nx = 0, ny = 0;
    const double sdi = inner_distance(s.h.x, s.h.y, nx, ny);
    const double ci =
        edge_coverage(sdi, std::fabs(nx * eu[0] + ny * eu[1]), std::fabs(nx * ev[0] + ny * ev[1]));
    const float cin = static_cast<float>(std::clamp(ci, 0.0, 1.0));
    const float paint = cin * ink_at(s.h.x, s.h.y) + (1.0f - cin) * outer.paint_at(s.h.x, s.h.y);
    if (s.sd <= -outer.band) {
      return HShader::grey(paint);
    }
    const double co = edge_coverage(s.sd, std::fabs(s.nx * eu[0] + s.ny * eu[1]),
                                    std::fabs(s.nx * ev[0] + s.ny * ev[1]));
    const float cout = static_cast<float>(std::clamp(co, 0.0, 1.0));
    return HShader::grey(cout * paint + (1.0f - cout) * outer.deck_or_clutter(s.h.x, s.h.y));
  }

  Rgb shade_pixel(const Sample* s, int S) const noexcept {
    if (s[0].region != kInk) {
      return outer.shade_pixel(s, S);
    }
    double cx = 0, cy = 0, eu[2], ev[2];
    pixel_footprint(s, S, cx, cy, eu, ev);
    return HShader::grey(ink_at(cx, cy));
  }
};

// The outer shader with the inner H painted on it: ink at the outer's deck radiance (dark on
// the light paint of a light-on-dark outer), an edge band of 0.45 × its thinnest stroke.
inline NestedHShader nested_h_shader(const HShader& outer, const InnerMarker& in) noexcept {
  const HMarkerTarget& h = std::get<HMarkerTarget>(in.target);
  NestedHShader n;
  n.outer = outer;
  n.f = InnerFrame::of(in);
  HShader& s = n.inner;
  s = outer;
  s.L = 0.5 * h.length_m;
  s.W = 0.5 * h.width_m;
  s.I = s.W - h.stroke_m;
  s.C = 0.5 * h.crossbar_height_m;
  s.rin = s.rout = 0;
  s.draw_marker = true;
  s.draw_ring = false;
  s.band = std::min(outer.band, 0.45 * std::min(h.stroke_m, h.crossbar_height_m));
  const double reach = std::sqrt(s.L * s.L + s.W * s.W) + 2 * s.band;
  n.inner_reach2 = reach * reach;
  n.ink = outer.deck;
  return n;
}

}  // namespace deckhand::render
