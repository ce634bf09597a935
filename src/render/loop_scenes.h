#pragma once
// The loop renderer's two scenes (loop_renderer.h), internal to it: HScene (H-1, and H-1N's
// inner H as ink on the outer's paint) and MoireScene (MT-1), built on the full renderer's
// shaders (shaders.h, nested_shaders.h) and the closed-form optics of loop_optics.h.
//
// What the tile rasteriser asks a scene: its regions (the full renderer's own interior test),
// the smooth layers it evaluates on a coarse grid and interpolates across a tile (the textured
// surfaces), what of the scene lies within a tile's reach (prepare), and a pixel's radiance —
// inside one region, or in an edge tile with each boundary weighted by its blurred coverage in
// closed form.
//
// Every member is const and noexcept; a scene is a value type of pointers into the frame's
// shaders and the renderer's tables, valid for one render_into(). Header-only: included by
// loop_renderer.cpp alone (its per-pixel compile options).
#include <algorithm>
#include <cmath>

#include "render/loop_optics.h"
#include "render/nested_shaders.h"
#include "render/shaders.h"

namespace deckhand::render::loop {

constexpr int kMaxLayers = 2;

// H-1: the H as three rectangles (uprights and crossbar, disjoint: their blurred indicators
// add up to the union's), the ring along its radius. Layers: paint, deck.
struct HScene {
  const HShader* s = nullptr;
  const NormalCdf* cdf = nullptr;
  const SinTable* sin_table = nullptr;
  // H-1N (SPEC §9): the inner H as ink on the outer's paint, three rectangles in its frame I
  // (NestedHShader's geometry and ink); null for H-1. Tiles that reach it are edge tiles.
  const NestedHShader* nested = nullptr;

  struct Prep {
    bool h = true, ring = true;  // within the tile's reach
    bool ink = false;
    double ring_lo2 = 0, ring_hi2 = 0;
    double ink_isx = 0, ink_isy = 0;  // the blur along I's axes
  };

  bool near_inner(const PlaneHit& c, double rho) const noexcept {
    double xi = 0, yi = 0;
    nested->f.point(c.x, c.y, xi, yi);
    const double r = std::sqrt(nested->inner_reach2) + rho;
    return xi * xi + yi * yi < r * r;
  }
  bool interior(const PlaneHit& c, double rho, int& region) const noexcept {
    if (!s->interior(c, rho, region)) {
      return false;
    }
    return nested == nullptr || region != HShader::kPaint || !near_inner(c, rho);
  }
  // Layers an interior region reads (bit mask), or all for an edge tile (region −1).
  unsigned layers_for(int region) const noexcept {
    return region == HShader::kPaint ? 1u : (region == HShader::kDeck ? 2u : 3u);
  }
  void layers_at(double x, double y, unsigned mask, float* out) const noexcept {
    if ((mask & 1u) != 0) {
      out[0] = s->paint_at(x, y);
    }
    if ((mask & 2u) != 0) {
      out[1] = s->deck_at(x, y);
    }
  }
  bool grey_tile(const PlaneHit&, double) const noexcept { return true; }
  bool layer_region(int) const noexcept { return true; }
  int region_layer(int region) const noexcept { return region == HShader::kPaint ? 0 : 1; }
  Rgb interior_pixel(int, const PlaneHit&, const TileBlur&, const Prep&) const noexcept {
    return {};
  }
  bool interior_row(int, const PlaneHit&, const PlaneHit&, int, int, const TileBlur&, const Prep&,
                    float*) const noexcept {
    return false;
  }
  void prepare(const PlaneHit& c, double rho, const TileBlur& b, Prep& p) const noexcept {
    const double reach = kReachSigma * std::sqrt(b.cov.xx + b.cov.yy);
    p.h = s->draw_marker && std::fabs(c.x) < s->L + rho && std::fabs(c.y) < s->W + rho;
    const double r = std::hypot(c.x, c.y);
    p.ring = s->draw_ring && r < s->rout + rho && r > s->rin - rho;
    const double lo = std::max(0.0, s->rin - reach), hi = s->rout + reach;
    p.ring_lo2 = lo * lo;
    p.ring_hi2 = hi * hi;
    p.ink = nested != nullptr && p.h && near_inner(c, rho);
    if (p.ink) {
      const InnerFrame& f = nested->f;
      p.ink_isx = 1.0 / std::sqrt(b.cov.along(f.c, f.s));
      p.ink_isy = 1.0 / std::sqrt(b.cov.along(-f.s, f.c));
    }
  }

  // Coverage of the three rectangles of an H of half-sizes (L, W, I, C) at (x, y) in its frame.
  double h_cover(const HShader& h, double x, double y, double isx, double isy) const noexcept {
    double c = 0.0;
    const double bx = cdf->box(x, -h.L, h.L, isx);
    if (bx > 0.0) {
      c += bx * (cdf->box(y, h.I, h.W, isy) + cdf->box(y, -h.W, -h.I, isy));
    }
    const double cx = cdf->box(x, -h.C, h.C, isx);
    if (cx > 0.0) {
      c += cx * cdf->box(y, -h.I, h.I, isy);
    }
    return c;
  }
  double cover(double x, double y, const TileBlur& b, const Prep& p) const noexcept {
    double c = p.h ? h_cover(*s, x, y, b.isx, b.isy) : 0.0;
    if (p.ring) {
      const double r2 = x * x + y * y;
      if (r2 < p.ring_hi2 && r2 > p.ring_lo2) {
        const double r = std::sqrt(r2);
        const double sr = std::sqrt(b.cov.along(x / r, y / r));
        c += cdf->box(r, s->rin, s->rout, 1.0 / sr);
      }
    }
    return c < 1.0 ? c : 1.0;
  }
  Rgb edge_pixel(const PlaneHit& h, const TileBlur& b, const float* layer,
                 const Prep& p) const noexcept {
    const float k = static_cast<float>(cover(h.x, h.y, b, p));
    float v = k * layer[0] + (1.0f - k) * layer[1];
    if (p.ink) {
      double xi = 0, yi = 0;
      nested->f.point(h.x, h.y, xi, yi);
      const float ki =
          std::min(k, static_cast<float>(h_cover(nested->inner, xi, yi, p.ink_isx, p.ink_isy)));
      if (ki > 0.0f) {
        v += ki * (nested->ink_at(h.x, h.y) - layer[0]);
      }
    }
    return {v, v, v};
  }
};

// MT-1: the board and the windows as rectangles, the lights along their radius; inside the
// board the windows' ruling and the lights' hotspots as the full renderer shades them. Layer:
// the floor's texture.
struct MoireScene {
  const MoireShader* s = nullptr;
  const NormalCdf* cdf = nullptr;
  const SinTable* sin_table = nullptr;

  struct Prep {
    bool board_edge = true;  // the board's boundary within reach (else: inside or outside)
    bool inside_board = true;
    int windows[4] = {0, 1, 2, 3};
    int window_count = 0;
    int lights[5] = {0, 1, 2, 3, 4};
    int light_count = 0;
    TileRuling ruling[4];
  };

  bool interior(const PlaneHit& c, double rho, int& region) const noexcept {
    return s->interior(c, rho, region);
  }
  unsigned layers_for(int region) const noexcept {
    return region < 0 || region == MoireShader::kFloor ? 1u : 0u;
  }
  void layers_at(double x, double y, unsigned mask, float* out) const noexcept {
    if ((mask & 1u) != 0) {
      out[0] = kFloorGrey * (0.5f + s->texture->sample(x, y));
    }
  }
  bool grey_tile(const PlaneHit& c, double rho) const noexcept {
    for (const MoireShader::Light& l : s->lights) {
      const double dx = c.x - l.cx, dy = c.y - l.cy;
      if (dx * dx + dy * dy < (l.r + rho) * (l.r + rho)) {
        return false;
      }
    }
    return true;
  }
  bool layer_region(int region) const noexcept {
    return region == MoireShader::kFloor || region == MoireShader::kBoard;
  }
  int region_layer(int region) const noexcept { return region == MoireShader::kFloor ? 0 : -1; }

  void prepare(const PlaneHit& c, double rho, const TileBlur& b, Prep& p) const noexcept {
    const double m = std::max(std::fabs(c.x), std::fabs(c.y));
    p.board_edge = m > s->half - rho && m < s->half + rho;
    p.inside_board = m <= s->half;
    p.window_count = 0;
    for (int i = 0; i < s->window_count; ++i) {
      const MoireShader::Window& w = s->windows[static_cast<std::size_t>(i)];
      const double out =
          std::max(std::max(w.x0 - c.x, c.x - w.x1), std::max(w.y0 - c.y, c.y - w.y1));
      if (out < rho) {
        p.ruling[p.window_count].prepare(w, b, s->pixel_optics);
        p.windows[p.window_count++] = i;
      }
    }
    p.light_count = 0;
    for (int i = 0; i < 5; ++i) {
      const MoireShader::Light& l = s->lights[static_cast<std::size_t>(i)];
      const double dx = c.x - l.cx, dy = c.y - l.cy;
      if (dx * dx + dy * dy < (l.r + rho) * (l.r + rho)) {
        p.lights[p.light_count++] = i;
      }
    }
  }

  // The carrier's and the fringe's phase (periods) of window w at a hit (window_radiance's).
  void phases(const MoireShader::Window& w, const PlaneHit& h, double& u,
              double& phi) const noexcept {
    const double dperp2 = h.dx * h.dx + h.dy * h.dy;
    const double denom = std::sqrt(s->n2 * h.dz * h.dz + s->n2m1 * dperp2);
    const double ds = w.axis == 0 ? h.dx : h.dy;
    const double pos = w.axis == 0 ? h.x : h.y;
    phi = (s->gap * ds / denom - w.delta) * w.inv_lambda;
    u = (pos - w.s0) * w.inv_lambda;
  }

  // A row of a block inside a window: the phases at the tile row's two ends, linear between
  // (the refraction's phase bends over the window, not over 16 pixels).
  bool interior_row(int region, const PlaneHit& left, const PlaneHit& right, int i0, int n,
                    const TileBlur&, const Prep& p, float* out) const noexcept {
    if (region < MoireShader::kWindow) {
      return false;
    }
    for (int k = 0; k < p.window_count; ++k) {
      if (p.windows[k] == region - MoireShader::kWindow && !p.ruling[k].exact) {
        const MoireShader::Window& w = s->windows[static_cast<std::size_t>(p.windows[k])];
        double u0 = 0, u1 = 0, phi0 = 0, phi1 = 0;
        phases(w, left, u0, phi0);
        phases(w, right, u1, phi1);
        p.ruling[k].row(u0, u1, phi0, phi1, i0, n, static_cast<float>(s->backlight), out);
        return true;
      }
    }
    return false;
  }

  // The window's radiance at a pixel (MoireShader::window_radiance with the tile's ruling).
  float window(int slot, const PlaneHit& h, const TileBlur& b, const Prep& p) const noexcept {
    const MoireShader::Window& w = s->windows[static_cast<std::size_t>(p.windows[slot])];
    if (p.ruling[slot].exact) {
      return s->window_radiance(w, h, b.eu, b.ev, s->pixel_optics).r;
    }
    const double dperp2 = h.dx * h.dx + h.dy * h.dy;
    const double denom = std::sqrt(s->n2 * h.dz * h.dz + s->n2m1 * dperp2);
    const double ds = w.axis == 0 ? h.dx : h.dy;
    const double pos = w.axis == 0 ? h.x : h.y;
    const double phi = (s->gap * ds / denom - w.delta) * w.inv_lambda;
    const double u = (pos - w.s0) * w.inv_lambda;
    return static_cast<float>(s->backlight * p.ruling[slot].transmission(u, phi, *sin_table));
  }

  Rgb interior_pixel(int region, const PlaneHit& h, const TileBlur& b,
                     const Prep& p) const noexcept {
    if (region >= MoireShader::kWindow) {
      for (int k = 0; k < p.window_count; ++k) {
        if (p.windows[k] == region - MoireShader::kWindow) {
          const float v = window(k, h, b, p);
          return {v, v, v};
        }
      }
      return s->window_radiance(s->windows[static_cast<std::size_t>(region - MoireShader::kWindow)],
                                h, b.eu, b.ev, s->pixel_optics);
    }
    if (region >= MoireShader::kLight) {
      return s->light_at(region - MoireShader::kLight, h.x, h.y);
    }
    return {kBoardBlack, kBoardBlack, kBoardBlack};
  }

  Rgb edge_pixel(const PlaneHit& h, const TileBlur& b, const float* layer,
                 const Prep& p) const noexcept {
    const double x = h.x, y = h.y;
    const double board =
        p.board_edge ? cdf->box(x, -s->half, s->half, b.isx) * cdf->box(y, -s->half, s->half, b.isy)
                     : (p.inside_board ? 1.0 : 0.0);
    Rgb out{};
    if (board < 1.0) {
      const float f = (1.0f - static_cast<float>(board)) * layer[0];
      out = {f, f, f};
    }
    if (board <= 0.0) {
      return out;
    }
    double rest = 1.0;
    Rgb inner{};
    for (int k = 0; k < p.window_count; ++k) {
      const MoireShader::Window& w = s->windows[static_cast<std::size_t>(p.windows[k])];
      const double bx = cdf->box(x, w.x0, w.x1, b.isx);
      if (bx <= 0.0) {
        continue;
      }
      const double c = bx * cdf->box(y, w.y0, w.y1, b.isy);
      if (c <= 0.0) {
        continue;
      }
      const float v = static_cast<float>(c) * window(k, h, b, p);
      inner.r += v;
      inner.g += v;
      inner.b += v;
      rest -= c;
    }
    for (int k = 0; k < p.light_count; ++k) {
      const int i = p.lights[k];
      const MoireShader::Light& l = s->lights[static_cast<std::size_t>(i)];
      const double qx = x - l.cx, qy = y - l.cy;
      const double d = std::sqrt(qx * qx + qy * qy);
      const double sr =
          d > 0.0 ? std::sqrt(b.cov.along(qx / d, qy / d)) : std::sqrt(0.5 * (b.cov.xx + b.cov.yy));
      const double c = (*cdf)((l.r - d) / sr);
      if (c <= 0.0) {
        continue;
      }
      // The hotspot's tilt exists on the disc only: a blurred rim pixel outside it takes the
      // rim's radiance (exp(κ·s) carried on past the rim made the bright side's halo brighter
      // than the full renderer's blurred disc, 1.7× its centroid shift).
      const double rim = d > l.r ? l.r / d : 1.0;
      const Rgb v = s->light_at(i, l.cx + rim * qx, l.cy + rim * qy);
      inner.r += static_cast<float>(c) * v.r;
      inner.g += static_cast<float>(c) * v.g;
      inner.b += static_cast<float>(c) * v.b;
      rest -= c;
    }
    const float black = static_cast<float>(std::max(rest, 0.0)) * kBoardBlack;
    const float bw = static_cast<float>(board);
    out.r += bw * (inner.r + black);
    out.g += bw * (inner.g + black);
    out.b += bw * (inner.b + black);
    return out;
  }
};

}  // namespace deckhand::render::loop
