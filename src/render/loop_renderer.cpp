#include "render/loop_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "render/det_math.h"
#include "render/light_profile.h"
#include "render/nested_shaders.h"
#include "render/pose_math.h"
#include "render/random.h"
#include "render/ray_table.h"
#include "render/sensor.h"
#include "render/shaders.h"
#include "render/texture.h"

namespace deckhand::render {
namespace {

constexpr int kT = LoopRenderer::kTile;
constexpr int kNoiseBits = 16;  // 256 KiB: the table stays in the L2 cache
constexpr std::uint32_t kNoiseMask = (1u << kNoiseBits) - 1u;
// An edge further than this many σ of the blur is entirely on one side (Φ(3.5) = 1 − 2.3e-4,
// 0.05 DN of the H's contrast).
constexpr double kReachSigma = 3.5;

// Φ, the standard normal CDF, tabulated on [−kZ, kZ] and interpolated linearly (error < 2e-6),
// built by Simpson's rule over det::exp so the table is the same on every architecture.
class NormalCdf {
 public:
  static constexpr double kZ = kReachSigma;
  static constexpr int kPerUnit = 256;
  static constexpr int kN = static_cast<int>(2 * kZ) * kPerUnit + 1;

  NormalCdf() {
    const double h = 1.0 / kPerUnit;
    const double norm = 1.0 / std::sqrt(2.0 * kPi);
    auto pdf = [&](double x) { return norm * det::exp(-0.5 * x * x); };
    double acc = 2.3262907903552504e-4;  // Φ(−3.5)
    table_[0] = acc;
    for (int i = 1; i < kN; ++i) {
      const double a = -kZ + (i - 1) * h;
      acc += h / 6.0 * (pdf(a) + 4.0 * pdf(a + 0.5 * h) + pdf(a + h));
      table_[static_cast<std::size_t>(i)] = acc;
    }
  }
  double operator()(double z) const noexcept {
    if (z <= -kZ) {
      return 0.0;
    }
    if (z >= kZ) {
      return 1.0;
    }
    const double f = (z + kZ) * kPerUnit;
    const int i = static_cast<int>(f);
    const double t = f - i;
    const double a = table_[static_cast<std::size_t>(i)];
    return a + t * (table_[static_cast<std::size_t>(i) + 1] - a);
  }
  // Blurred indicator of [lo, hi] at v for a blur of 1/inv_sigma.
  double box(double v, double lo, double hi, double inv_sigma) const noexcept {
    const double a = (v - lo) * inv_sigma, b = (hi - v) * inv_sigma;
    if (a <= -kZ || b <= -kZ) {
      return 0.0;
    }
    if (a >= kZ && b >= kZ) {
      return 1.0;
    }
    return std::max(0.0, (*this)(a) + (*this)(b)-1.0);
  }

 private:
  std::array<double, kN> table_{};
};

// N(0, 1) samples shared by every loop renderer (built once, read-only).
const std::vector<float>& noise_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(std::size_t{1} << kNoiseBits);
    GaussianSampler g(0x6c6f6f70ULL);
    g.fill(t.data(), t.size());
    return t;
  }();
  return table;
}

// The pixel's blur in the target plane: Σ = σ²(eu euᵀ + ev evᵀ) + Δ Δᵀ / 12.
struct Cov2 {
  double xx = 0, xy = 0, yy = 0;
  double along(double nx, double ny) const noexcept {
    return nx * nx * xx + 2.0 * nx * ny * xy + ny * ny * yy;
  }
};

FrameGeometry loop_geometry(const Pose& T_TC) {
  FrameGeometry g{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      g.R[3 * i + j] = T_TC.R(i, j);
    }
    g.o[i] = T_TC.p(i);
  }
  return g;
}

void refuse(bool bad, const char* what) {
  if (bad) {
    throw std::invalid_argument(what);
  }
}

// ---- the two scenes ----------------------------------------------------------------------------
//
// What the tile rasteriser asks a scene: its regions (the full renderer's own interior test),
// the smooth layers it evaluates on a coarse grid and interpolates across a tile (the textured
// surfaces), what of the scene lies within a tile's reach (prepare), and a pixel's radiance —
// inside one region, or in an edge tile with each boundary weighted by its blurred coverage in
// closed form.

constexpr int kMaxLayers = 2;

// What a pixel of one tile needs besides its position: the footprint (for the moiré ruling, with
// the exposure's sweep), the blur in the plane and its reciprocal σ along x and y.
struct TileBlur {
  double eu[2] = {0, 0}, ev[2] = {0, 0};
  Cov2 cov;
  double isx = 0, isy = 0;
};

// sin and cos of 2π·x (x in periods) from a 4096-entry table, linearly interpolated (error
// < 3e-7, far below what an 8-bit pixel shows), built with det_math: the same everywhere.
class SinTable {
 public:
  static constexpr int kN = 4096;
  SinTable() {
    for (int i = 0; i <= kN + kN / 4; ++i) {
      t_[static_cast<std::size_t>(i)] = det::sin(2.0 * kPi * i / kN);
    }
  }
  void sincos(double x, double& s, double& c) const noexcept {
    const double f = (x - det::floor_fast(x)) * kN;
    const int i = static_cast<int>(f);
    const double r = f - i;
    const double* p = &t_[static_cast<std::size_t>(i)];
    s = p[0] + r * (p[1] - p[0]);
    c = p[kN / 4] + r * (p[kN / 4 + 1] - p[kN / 4]);
  }

 private:
  std::array<double, kN + kN / 4 + 1> t_{};
};

// The moiré window's ruling over a pixel (ruling.h, ruling_pair_filtered with lens_only) with
// what is constant across a tile worked out once: the footprint's widths along the window's
// axis, the harmonics the lens lets through and each one's weight (amplitude, the footprint's
// box, the lens's attenuation). Per pixel only the fringe phase and the carrier's phase remain.
struct TileRuling {
  static constexpr int kMaxHarmonics = 16;
  int n_max = 0;
  bool exact = false;  // outside the fast path's range: ruling_pair_filtered itself
  double weight[kMaxHarmonics + 1] = {};

  void prepare(const MoireShader::Window& w, const TileBlur& b, const RulingOptics& o) noexcept {
    const int k = w.axis;
    const double a = std::fabs(b.eu[k]) * w.inv_lambda, bb = std::fabs(b.ev[k]) * w.inv_lambda;
    exact = o.sharp();
    n_max = 0;
    const double f2 = a * a + bb * bb;
    if (exact || f2 >= o.cut2) {
      return;
    }
    const int n = static_cast<int>(std::sqrt(o.cut2 / f2));
    if (n > kMaxHarmonics) {
      exact = true;
      return;
    }
    n_max = n;
    for (int h = 1; h <= n; ++h) {
      const double dn = h;
      double sa = 0, ca = 0, sb = 0, cb = 0;
      det::sincos_pi(dn * a, sa, ca);
      det::sincos_pi(dn * bb, sb, cb);
      const double box_a = a > 1e-9 ? sa / (kPi * dn * a) : 1.0;
      const double box_b = bb > 1e-9 ? sb / (kPi * dn * bb) : 1.0;
      weight[h] = 2.0 / (kPi * dn) * box_a * box_b *
                  ruling_detail::neg_exp(o.two_pi2_sigma2 * dn * dn * f2);
    }
  }

  // Transmission at carrier phase u and fringe phase phi (periods).
  double transmission(double u, double phi, const SinTable& sin_table) const noexcept {
    const double pw = phi - det::floor_fast(phi + 0.5);
    const double w = 0.5 - std::fabs(pw);
    if (w <= 0.0 || n_max == 0) {
      return w > 0.0 ? w : 0.0;
    }
    double s_t = 0, c_t = 0, s_w = 0, c_w = 0;
    sin_table.sincos(u + 0.5 * pw, s_t, c_t);  // 2π(u − c), c = −pw/2
    sin_table.sincos(0.5 * w, s_w, c_w);       // πw
    double cos_n1 = 1.0, cos_n = c_t, sw_n1 = 0.0, sw_n = s_w, t = w;
    for (int n = 1; n <= n_max; ++n) {
      t += weight[n] * sw_n * cos_n;
      const double cos_next = 2.0 * c_t * cos_n - cos_n1;
      cos_n1 = cos_n;
      cos_n = cos_next;
      const double sw_next = 2.0 * c_w * sw_n - sw_n1;
      sw_n1 = sw_n;
      sw_n = sw_next;
    }
    return t;
  }

  // sin and cos of 2πr as polynomials (the reduction and the quadrant folding are selects), so
  // that a row of them vectorises. Error < 4e-8.
  static void sincos_2pi(double r, double& s, double& c) noexcept {
    double t = static_cast<double>(static_cast<int>(r + 0.5));
    t = t > r + 0.5 ? t - 1.0 : t;
    const double z0 = 2.0 * (r - t);  // [−1, 1)
    const bool fold = z0 > 0.5 || z0 < -0.5;
    const double z = fold ? (z0 > 0.0 ? 1.0 : -1.0) - z0 : z0;  // [−1/2, 1/2]
    const double x = kPi * z, x2 = x * x;
    s = x * (1.0 + x2 * (-1.0 / 6 +
                         x2 * (1.0 / 120 +
                               x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800))))));
    const double cz =
        1.0 + x2 * (-0.5 + x2 * (1.0 / 24 +
                                 x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
                                                                              x2 / 479001600.0)))));
    c = fold ? -cz : cz;
  }

  // `scale` × the transmission of n pixels whose phases run linearly from (u0, phi0) to
  // (u1, phi1) over kT pixels, starting at pixel i0; four at a time.
  void row(double u0, double u1, double phi0, double phi1, int i0, int n, float scale,
           float* __restrict out) const noexcept {
    double t[kT];
    for (int i = 0; i < n; ++i) {
      const double f = static_cast<double>(i0 + i) * (1.0 / kT);
      const double phi = phi0 + f * (phi1 - phi0), u = u0 + f * (u1 - u0);
      double rp = static_cast<double>(static_cast<int>(phi + 0.5 + 64.0)) - 64.0;
      rp = rp > phi + 0.5 ? rp - 1.0 : rp;
      const double pw = phi - rp;
      const double w = 0.5 - std::fabs(pw);
      double s_t = 0, c_t = 0, s_w = 0, c_w = 0;
      sincos_2pi(u + 0.5 * pw, s_t, c_t);
      sincos_2pi(0.5 * w, s_w, c_w);
      double cos_n1 = 1.0, cos_n = c_t, sw_n1 = 0.0, sw_n = s_w, acc = w;
      for (int h = 1; h <= n_max; ++h) {
        acc += weight[h] * sw_n * cos_n;
        const double cos_next = 2.0 * c_t * cos_n - cos_n1;
        cos_n1 = cos_n;
        cos_n = cos_next;
        const double sw_next = 2.0 * c_w * sw_n - sw_n1;
        sw_n1 = sw_n;
        sw_n = sw_next;
      }
      t[i] = w > 0.0 ? acc : 0.0;
    }
    for (int i = 0; i < n; ++i) {
      out[i] = scale * static_cast<float>(t[i]);
    }
  }
};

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
      const Rgb v = s->light_at(i, x, y);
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

}  // namespace

struct LoopRenderer::Impl {
  CameraFile camera;
  TargetFile target;
  int W, H, C;
  PixelFormat format;
  int NX, NY;                                    // tiles per row, per column
  std::vector<Ray> node_rays;                    // (NX + 1) × (NY + 1) tile corners
  std::shared_ptr<const std::vector<Ray>> rays;  // pixel centres
  SensorChain sensor;
  TextureTile texture;
  NormalCdf cdf;
  SinTable sin_table;
  const std::vector<float>& noise = noise_table();
  double sigma_eff2;              // pixel aperture and PSF, px²
  bool linear_curve;              // γ = 1: the sensor's curve is computed, not looked up
  float read2 = 0, shot_dn2 = 0;  // read noise², shot noise² per unit of full scale [DN²]
  struct Node {
    PlaneHit h;
    double mx, my;  // the plane point's sweep over the exposure (motion)
    bool valid;
  };
  std::vector<Node> nodes;
  std::vector<float> lin;  // one tile's linear radiance, C planes of kT × kT
  std::array<LightAppearance, 5> lights_key{};
  std::array<double, 5> kappa{}, tilt_mean{};
  bool lights_valid = false;
  std::uint32_t interior_tiles = 0;

  Impl(const CameraFile& cam, const TargetFile& tgt)
      : camera(cam),
        target(tgt),
        W(cam.model.width()),
        H(cam.model.height()),
        C(cam.model.pixel_format() == PixelFormat::kGrey ? 1 : 3),
        format(cam.model.pixel_format()),
        NX((W + kT - 1) / kT),
        NY((H + kT - 1) / kT),
        sensor(cam.sensor, cam.model.width(), cam.model.height()) {
    refuse(!LoopRenderer::supports(tgt), "loop renderer: not an MT-1, H-1 or H-1N target");
    refuse(format != PixelFormat::kGrey && format != PixelFormat::kYuyv &&
               format != PixelFormat::kRgb24,
           "loop renderer: the camera's pixel format must be GREY, YUYV or RGB24");
    refuse(W % kT != 0 && format == PixelFormat::kYuyv && W % 2 != 0,
           "loop renderer: YUYV needs an even image width");
    rays = shared_ray_table(cam.model, 1);
    node_rays.resize(static_cast<std::size_t>(NX + 1) * static_cast<std::size_t>(NY + 1));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int j = 0; j <= NY; ++j) {
      for (int i = 0; i <= NX; ++i) {
        const auto xn = cam.model.undistort_pixel(Vec2(i * kT, j * kT));
        node_rays[static_cast<std::size_t>(j) * (NX + 1) + static_cast<std::size_t>(i)] =
            xn ? Ray{static_cast<float>(xn->x()), static_cast<float>(xn->y())} : Ray{nan, nan};
      }
    }
    nodes.resize(node_rays.size());
    LX = NX * kLayerPerTile + 1;
    LY = NY * kLayerPerTile + 1;
    layer_grid.resize(static_cast<std::size_t>(LX) * LY * kMaxLayers * kLayerValues);
    lin.resize(static_cast<std::size_t>(C) * kT * kT);
    const double psf = cam.sensor.psf_sigma_px;
    sigma_eff2 = psf * psf + 1.0 / 12.0;
    linear_curve = cam.sensor.gamma == 1.0;
    read2 = static_cast<float>(cam.sensor.read_noise_dn * cam.sensor.read_noise_dn);
    shot_dn2 = static_cast<float>(255.0 * 255.0 / cam.sensor.full_well_e);
  }

  void check(const RenderRequest& req) const {
    refuse(!(req.exposure_gain > 0) || !std::isfinite(req.exposure_gain),
           "render request: exposure_gain must be positive");
    const HSceneOptions& h = req.h;
    refuse(!h.occluders.empty() || h.clutter_count != 0 || h.wear != 0.0 || h.rain_streaks != 0 ||
               h.glare_strength != 0.0 || h.illumination_gradient != 0.0 || !h.draw_marker,
           "loop renderer: occluders, clutter, wear, rain, glare, gradients and a marker-free "
           "deck need the full renderer");
    refuse(!req.moire.occluders.empty() || req.moire.backlight_gradient != 0.0,
           "loop renderer: moire occluders and backlight gradients need the full renderer");
    for (const LightAppearance& l : req.moire.lights) {
      refuse(!(l.brightness >= 0) || !std::isfinite(l.brightness),
             "render request: light brightness must be >= 0");
    }
  }

  void update_lights(const MoireSceneOptions& o, const MoireTarget& m) {
    bool same = lights_valid;
    for (std::size_t i = 0; i < 5 && same; ++i) {
      same = o.lights[i].hotspot_offset_m == lights_key[i].hotspot_offset_m;
    }
    if (same) {
      return;
    }
    for (std::size_t i = 0; i < 5; ++i) {
      const double off = o.lights[i].hotspot_offset_m.norm();
      kappa[i] = kappa_for_centroid(std::min(off / m.lights[i].radius_m, 0.9));
      double c = 0, mean = 1;
      tilt_moments(kappa[i], c, mean);
      tilt_mean[i] = mean;
    }
    lights_key = o.lights;
    lights_valid = true;
  }

  // The full renderer's MT-1 shader (renderer.cpp), without occluders.
  MoireShader moire_shader(const RenderRequest& req, const FrameGeometry& g) {
    const MoireTarget& m = std::get<MoireTarget>(target.target);
    update_lights(req.moire, m);
    MoireShader s;
    s.g = g;
    s.half = 0.5 * m.board_size_m;
    s.n2 = m.refractive_index * m.refractive_index;
    s.n2m1 = s.n2 - 1.0;
    s.gap = m.gap_m;
    for (std::size_t i = 0; i < 5; ++i) {
      const MoireLight& l = m.lights[i];
      const LightAppearance& a = req.moire.lights[i];
      MoireShader::Light& L = s.lights[i];
      L.cx = l.position_m.x();
      L.cy = l.position_m.y();
      L.r = l.radius_m;
      L.r2 = l.radius_m * l.radius_m;
      L.inv_r = 1.0 / l.radius_m;
      const double off = a.hotspot_offset_m.norm();
      L.kappa = off > 0 ? kappa[i] : 0.0;
      L.ux = off > 0 ? a.hotspot_offset_m.x() / off : 0.0;
      L.uy = off > 0 ? a.hotspot_offset_m.y() / off : 0.0;
      L.scale = static_cast<float>(a.brightness / (off > 0 ? tilt_mean[i] : 1.0));
    }
    s.window_count = 0;
    for (const MoireWindow& w : m.windows) {
      if (s.window_count == 4) {
        break;
      }
      s.windows[static_cast<std::size_t>(s.window_count++)] = {w.min_m.x(),
                                                               w.max_m.x(),
                                                               w.min_m.y(),
                                                               w.max_m.y(),
                                                               w.axis == MoireAxis::kX ? 0 : 1,
                                                               1.0 / w.wavelength_m,
                                                               w.start_m,
                                                               w.misalignment_m};
    }
    s.texture = &texture;
    s.backlight = kBacklight * req.moire.backlight_gain;
    s.gradient_per_m = 0.0;
    s.optics = RulingOptics(camera.sensor.psf_sigma_px, 1);
    s.optics.lens_only = true;  // no image-space PSF follows
    s.pixel_optics = s.optics;
    return s;
  }

  // The full renderer's H-1 shader (renderer.cpp), without clutter and occluders.
  HShader h_shader(const RenderRequest& req, const FrameGeometry& g) {
    const HMarkerTarget& hm = std::get<HMarkerTarget>(target.target);
    HShader s;
    s.g = g;
    s.L = 0.5 * hm.length_m;
    s.W = 0.5 * hm.width_m;
    s.I = s.W - hm.stroke_m;
    s.C = 0.5 * hm.crossbar_height_m;
    s.rin = hm.ring_outer_radius_m - hm.ring_width_m;
    s.rout = hm.ring_outer_radius_m;
    const double reach = std::max(std::hypot(s.L, s.W), s.rout) + 2 * s.band;
    s.reach2 = reach * reach;
    s.draw_marker = req.h.draw_marker;
    s.draw_ring = req.h.draw_ring && hm.ring_width_m > 0;
    const bool light_on_dark = hm.polarity == MarkerPolarity::kLightOnDark;
    const float paint = static_cast<float>(sensor.linear_from_dn(req.h.paint_dn));
    const float deck = static_cast<float>(sensor.linear_from_dn(req.h.deck_dn));
    s.marker = light_on_dark ? paint : deck;
    s.deck = light_on_dark ? deck : paint;
    s.wear = 0.0;
    s.texture = &texture;
    return s;
  }

  // Every tile corner's hit with the plane, and its sweep over the exposure.
  void hit_nodes(const FrameGeometry& g, const FrameGeometry* g0, const FrameGeometry* g1) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      Node& n = nodes[k];
      const Ray& r = node_rays[k];
      n.valid = !std::isnan(r.x) && hit_plane(g, r.x, r.y, 0.0, n.h);
      n.mx = n.my = 0.0;
      if (n.valid && g0 != nullptr) {
        PlaneHit a{}, b{};
        if (hit_plane(*g0, r.x, r.y, 0.0, a) && hit_plane(*g1, r.x, r.y, 0.0, b)) {
          n.mx = b.x - a.x;
          n.my = b.y - a.y;
        }
      }
    }
  }

  // Plane coordinates and ray directions across one tile, bilinear between its corners' hits
  // (the map from pixels to the plane is smooth: over 16 px the interpolation is within
  // ~0.01 px of the exact hit for the reference cameras, tests/unit/render/test_loop_renderer).
  struct TileMap {
    const Node* q[4];
    bool valid() const noexcept { return q[0]->valid && q[1]->valid && q[2]->valid && q[3]->valid; }
    // Row j's left and right ends, then along the row.
    void row(int j, PlaneHit& left, PlaneHit& right) const noexcept {
      const double fb = static_cast<double>(j) / kT;
      auto lerp = [fb](double a, double b) { return a + fb * (b - a); };
      left.x = lerp(q[0]->h.x, q[2]->h.x);
      left.y = lerp(q[0]->h.y, q[2]->h.y);
      left.dx = lerp(q[0]->h.dx, q[2]->h.dx);
      left.dy = lerp(q[0]->h.dy, q[2]->h.dy);
      left.dz = lerp(q[0]->h.dz, q[2]->h.dz);
      right.x = lerp(q[1]->h.x, q[3]->h.x);
      right.y = lerp(q[1]->h.y, q[3]->h.y);
      right.dx = lerp(q[1]->h.dx, q[3]->h.dx);
      right.dy = lerp(q[1]->h.dy, q[3]->h.dy);
      right.dz = lerp(q[1]->h.dz, q[3]->h.dz);
    }
    static void at(const PlaneHit& l, const PlaneHit& r, int i, bool rays, PlaneHit& h) noexcept {
      const double fa = static_cast<double>(i) / kT;
      h.x = l.x + fa * (r.x - l.x);
      h.y = l.y + fa * (r.y - l.y);
      if (rays) {
        h.dx = l.dx + fa * (r.dx - l.dx);
        h.dy = l.dy + fa * (r.dy - l.dy);
        h.dz = l.dz + fa * (r.dz - l.dz);
      }
    }
  };

  // The smooth layers (the textured surfaces) are evaluated once per frame on a grid of
  // kLayerStep pixels and interpolated bilinearly: texture detail finer than that (8 px: 2 cm on
  // H-1's deck from 2.5 m, 5 mm from 0.6 m) is smoothed away. The texture's finest octave has
  // 1 cm cells and a fifth of its amplitude (±3.5 DN on H-1's deck, under the read noise). Each
  // grid point keeps the layer's radiance and, through the sensor's curve at this frame's gain,
  // its DN and noise σ: a tile inside one surface is interpolated and encoded in DN directly.
  static constexpr int kLayerStep = 8;
  static constexpr int kLayerPerTile = kT / kLayerStep;
  static constexpr int kLayerValues = 3;  // radiance, DN, σ
  int LX = 0, LY = 0;                     // layer grid points per row, per column
  std::vector<float> layer_grid;          // LX × LY × kMaxLayers × kLayerValues

  template <class Scene>
  void build_layers(const Scene& sc, double gain) {
    PlaneHit l{}, r{}, h{};
    for (int gj = 0; gj < LY; ++gj) {
      for (int gi = 0; gi < LX; ++gi) {
        float* out =
            &layer_grid[(static_cast<std::size_t>(gj) * LX + gi) * kMaxLayers * kLayerValues];
        float v[kMaxLayers] = {0, 0};
        // From a tile that has the point on its border or inside and reaches the plane.
        for (int cand = 0; cand < 4; ++cand) {
          const int tx = std::min(gi / kLayerPerTile, NX - 1) - (cand & 1);
          const int ty = std::min(gj / kLayerPerTile, NY - 1) - (cand >> 1);
          if (tx < 0 || ty < 0) {
            continue;
          }
          const TileMap m = tile_map(tx, ty);
          const int i = gi * kLayerStep - tx * kT, j = gj * kLayerStep - ty * kT;
          if (!m.valid() || i < 0 || i > kT || j < 0 || j > kT) {
            continue;
          }
          m.row(j, l, r);
          TileMap::at(l, r, i, false, h);
          sc.layers_at(h.x, h.y, 3u, v);
          break;
        }
        for (int k = 0; k < kMaxLayers; ++k) {
          std::uint32_t clip = 0;
          out[k * kLayerValues] = v[k];
          to_dn(&v[k], 1, gain, &out[k * kLayerValues + 1], &out[k * kLayerValues + 2], clip);
        }
      }
    }
  }

  TileMap tile_map(int tx, int ty) const noexcept {
    const std::size_t n00 = static_cast<std::size_t>(ty) * (NX + 1) + static_cast<std::size_t>(tx);
    return TileMap{{&nodes[n00], &nodes[n00 + 1], &nodes[n00 + NX + 1], &nodes[n00 + NX + 2]}};
  }

  // One tile's rows of a layer value, interpolated from the frame's layer grid.
  struct LayerRows {
    static constexpr int kN = kLayerPerTile + 1;
    float g[kMaxLayers][kLayerValues][kN * kN];
    void load(const std::vector<float>& grid, int lx, int tx, int ty) noexcept {
      for (int gj = 0; gj < kN; ++gj) {
        for (int gi = 0; gi < kN; ++gi) {
          const float* v = &grid[(static_cast<std::size_t>(ty * kLayerPerTile + gj) * lx +
                                  static_cast<std::size_t>(tx * kLayerPerTile + gi)) *
                                 kMaxLayers * kLayerValues];
          for (int k = 0; k < kMaxLayers; ++k) {
            for (int q = 0; q < kLayerValues; ++q) {
              g[k][q][gj * kN + gi] = v[k * kLayerValues + q];
            }
          }
        }
      }
    }
    // Row j of value `q` (0 radiance, 1 DN, 2 σ) of `layer`, pixels [i0, i0 + n), into out.
    void expand(int j, int layer, int q, int i0, int n, float* __restrict out) const noexcept {
      const int gj = std::min(j / kLayerStep, kN - 2);
      const float t = static_cast<float>(j - gj * kLayerStep) * (1.0f / kLayerStep);
      const float* v = g[layer][q];
      float rw[kN];
      for (int k = 0; k < kN; ++k) {
        const float a = v[gj * kN + k], b = v[(gj + 1) * kN + k];
        rw[k] = a + t * (b - a);
      }
      if (i0 == 0 && n == kT) {
        for (int gi = 0; gi < kN - 1; ++gi) {
          const float a = rw[gi], d = rw[gi + 1] - rw[gi];
          for (int k = 0; k < kLayerStep; ++k) {
            out[gi * kLayerStep + k] = a + static_cast<float>(k) * (1.0f / kLayerStep) * d;
          }
        }
        return;
      }
      for (int i = 0; i < n; ++i) {
        const int x = i0 + i;
        const int gi = std::min(x / kLayerStep, kN - 2);
        const float f = static_cast<float>(x - gi * kLayerStep) * (1.0f / kLayerStep);
        out[i] = rw[gi] + f * (rw[gi + 1] - rw[gi]);
      }
    }
  };

  struct TileSetup {
    TileBlur blur;
    double mx = 0, my = 0;  // the exposure's sweep, plane
  };

  TileSetup setup_tile(const TileMap& m) const noexcept {
    TileSetup t;
    TileBlur& b = t.blur;
    b.eu[0] = (m.q[1]->h.x - m.q[0]->h.x) / kT;
    b.eu[1] = (m.q[1]->h.y - m.q[0]->h.y) / kT;
    b.ev[0] = (m.q[2]->h.x - m.q[0]->h.x) / kT;
    b.ev[1] = (m.q[2]->h.y - m.q[0]->h.y) / kT;
    t.mx = 0.25 * (m.q[0]->mx + m.q[1]->mx + m.q[2]->mx + m.q[3]->mx);
    t.my = 0.25 * (m.q[0]->my + m.q[1]->my + m.q[2]->my + m.q[3]->my);
    b.cov.xx = sigma_eff2 * (b.eu[0] * b.eu[0] + b.ev[0] * b.ev[0]) + t.mx * t.mx / 12.0;
    b.cov.xy = sigma_eff2 * (b.eu[0] * b.eu[1] + b.ev[0] * b.ev[1]) + t.mx * t.my / 12.0;
    b.cov.yy = sigma_eff2 * (b.eu[1] * b.eu[1] + b.ev[1] * b.ev[1]) + t.my * t.my / 12.0;
    b.isx = 1.0 / std::sqrt(b.cov.xx);
    b.isy = 1.0 / std::sqrt(b.cov.yy);
    return t;
  }

  // The centre and reach (plane) of pixels [i0, i1] × [j0, j1] of a tile: the farthest corner,
  // the blur's reach and half the exposure's sweep.
  static void block_reach(const TileMap& m, const TileSetup& t, int i0, int i1, int j0, int j1,
                          PlaneHit& c, double& rho) noexcept {
    PlaneHit l{}, r{}, p[4];
    m.row(j0, l, r);
    TileMap::at(l, r, i0, false, p[0]);
    TileMap::at(l, r, i1, false, p[1]);
    m.row(j1, l, r);
    TileMap::at(l, r, i0, false, p[2]);
    TileMap::at(l, r, i1, false, p[3]);
    c = PlaneHit{};
    c.x = 0.25 * (p[0].x + p[1].x + p[2].x + p[3].x);
    c.y = 0.25 * (p[0].y + p[1].y + p[2].y + p[3].y);
    double d2 = 0.0;
    for (const PlaneHit& q : p) {
      d2 = std::max(d2, (q.x - c.x) * (q.x - c.x) + (q.y - c.y) * (q.y - c.y));
    }
    const Cov2& v = t.blur.cov;
    rho = std::sqrt(d2) + kReachSigma * std::sqrt(v.xx + v.yy) +
          0.5 * std::sqrt(t.mx * t.mx + t.my * t.my);
  }

  template <class Scene>
  void render_tiles(const Scene& sc, const FrameGeometry& g, double gain, bool noisy,
                    Xoshiro256& rng, std::span<std::uint8_t> out, std::uint32_t& clipped) {
    interior_tiles = 0;
    build_layers(sc, gain);
    LayerRows grid;
    constexpr int kHalf = kT / 2;
    for (int ty = 0; ty < NY; ++ty) {
      for (int tx = 0; tx < NX; ++tx) {
        const int x0 = tx * kT, y0 = ty * kT;
        const int tw = std::min(kT, W - x0), th = std::min(kT, H - y0);
        const TileMap m = tile_map(tx, ty);
        const std::uint32_t noise_at =
            noisy ? static_cast<std::uint32_t>(rng.next() >> 44) % (kNoiseMask - 4 * kT * kT) : 0u;
        const float* nz = noise.data() + noise_at;
        if (!m.valid()) {
          // Near the horizon or the distortion's edge: every pixel on its own.
          shade_exact(sc, g, x0, y0, tw, th);
          encode_tile(x0, y0, tw, th, gain, noisy, nz, false, out, clipped);
          continue;
        }
        TileSetup t = setup_tile(m);
        PlaneHit c{};
        double rho = 0.0;
        block_reach(m, t, 0, kT, 0, kT, c, rho);
        int region = -1;
        const bool inside = sc.interior(c, rho, region);
        const bool grey = sc.grey_tile(c, rho);
        // The ruling sees the exposure's sweep as a further spread along its axis.
        const double eu0 = t.blur.eu[0], eu1 = t.blur.eu[1];
        t.blur.eu[0] = std::copysign(std::sqrt(eu0 * eu0 + t.mx * t.mx), eu0);
        t.blur.eu[1] = std::copysign(std::sqrt(eu1 * eu1 + t.my * t.my), eu1);
        grid.load(layer_grid, LX, tx, ty);
        if (inside && sc.layer_region(region) && (grey || C == 1)) {
          // One surface: interpolated and encoded in DN.
          ++interior_tiles;
          const int layer = sc.region_layer(region);
          float dn[kT], sg[kT];
          if (layer < 0) {
            const Rgb k = sc.interior_pixel(region, c, t.blur, typename Scene::Prep{});
            const float v = C == 1 ? (k.r + k.g + k.b) * (1.0f / 3.0f) : k.r;
            to_dn(&v, 1, gain, dn, sg, clipped);
            std::fill(dn + 1, dn + tw, dn[0]);
            std::fill(sg + 1, sg + tw, sg[0]);
          }
          for (int j = 0; j < th; ++j) {
            if (layer >= 0) {
              grid.expand(j, layer, 1, 0, tw, dn);
              grid.expand(j, layer, 2, 0, tw, sg);
            }
            grey_row(dn, sg, tw, noisy, nz + static_cast<std::size_t>(j) * 3 * kT,
                     out_row(out, x0, y0 + j));
          }
          continue;
        }
        typename Scene::Prep prep;
        sc.prepare(c, rho, t.blur, prep);
        if (inside) {
          ++interior_tiles;
          shade_block(sc, m, t, grid, prep, region, 0, 0, tw, th, grey);
        } else {
          // An edge tile: each quarter tested again, its interior shaded as one surface.
          for (int bj = 0; bj < th; bj += kHalf) {
            for (int bi = 0; bi < tw; bi += kHalf) {
              const int bw = std::min(kHalf, tw - bi), bh = std::min(kHalf, th - bj);
              PlaneHit bc{};
              double brho = 0.0;
              block_reach(m, t, bi, bi + kHalf, bj, bj + kHalf, bc, brho);
              int breg = -1;
              const bool binside = sc.interior(bc, brho, breg);
              shade_block(sc, m, t, grid, prep, binside ? breg : -1, bi, bj, bw, bh, grey);
            }
          }
        }
        encode_tile(x0, y0, tw, th, gain, noisy, nz, grey, out, clipped);
      }
    }
  }

  // Pixels [i0, i0 + bw) × [j0, j0 + bh) of a tile into lin: one region (≥ 0) or an edge block.
  template <class Scene>
  void shade_block(const Scene& sc, const TileMap& m, const TileSetup& t, const LayerRows& grid,
                   const typename Scene::Prep& prep, int region, int i0, int j0, int bw, int bh,
                   bool grey) noexcept {
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    PlaneHit l{}, r{}, h{};
    if (region >= 0 && sc.layer_region(region)) {
      const int layer = sc.region_layer(region);
      const Rgb k = layer < 0 ? sc.interior_pixel(region, h, t.blur, prep) : Rgb{};
      float v[kT];
      for (int j = j0; j < j0 + bh; ++j) {
        if (layer >= 0) {
          grid.expand(j, layer, 0, i0, bw, v);
        }
        for (int i = 0; i < bw; ++i) {
          const float x = layer >= 0 ? v[i] : k.r;
          store(Rgb{x, x, x}, j * kT + i0 + i, plane, grey);
        }
      }
      return;
    }
    float rows[kMaxLayers][kT] = {};
    float layer[kMaxLayers] = {0, 0};
    for (int j = j0; j < j0 + bh; ++j) {
      m.row(j, l, r);
      if (region >= 0 && sc.interior_row(region, l, r, i0, bw, t.blur, prep, rows[0])) {
        for (int i = 0; i < bw; ++i) {
          store(Rgb{rows[0][i], rows[0][i], rows[0][i]}, j * kT + i0 + i, plane, grey);
        }
        continue;
      }
      if (region < 0) {
        for (int k = 0; k < kMaxLayers; ++k) {
          grid.expand(j, k, 0, i0, bw, rows[k]);
        }
      }
      for (int i = 0; i < bw; ++i) {
        TileMap::at(l, r, i0 + i, true, h);
        const int px = j * kT + i0 + i;
        if (region >= 0) {
          store(sc.interior_pixel(region, h, t.blur, prep), px, plane, grey);
        } else {
          for (int k = 0; k < kMaxLayers; ++k) {
            layer[k] = rows[k][i];
          }
          store(sc.edge_pixel(h, t.blur, layer, prep), px, plane, grey);
        }
      }
    }
  }

  // A tile whose corners do not all reach the plane: each pixel's own ray and footprint.
  template <class Scene>
  void shade_exact(const Scene& sc, const FrameGeometry& g, int x0, int y0, int tw, int th) {
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    const Ray* table = rays->data();
    PlaneHit h{};
    for (int j = 0; j < th; ++j) {
      const int py = y0 + j;
      const Ray* row = table + static_cast<std::size_t>(py) * W;
      for (int i = 0; i < tw; ++i) {
        const int px = x0 + i;
        const Ray& ray = row[px];
        const int k = j * kT + i;
        if (std::isnan(ray.x) || !hit_plane(g, ray.x, ray.y, 0.0, h)) {
          store(Rgb{}, k, plane, false);
          continue;
        }
        TileBlur b;
        const Ray& ru = px + 1 < W ? row[px + 1] : row[px - 1];
        const Ray& rv = py + 1 < H ? row[px + W] : row[px - W];
        plane_footprint(g, h, ray, ru, rv, b.eu, b.ev);
        b.cov.xx = sigma_eff2 * (b.eu[0] * b.eu[0] + b.ev[0] * b.ev[0]) + 1e-18;
        b.cov.xy = sigma_eff2 * (b.eu[0] * b.eu[1] + b.ev[0] * b.ev[1]);
        b.cov.yy = sigma_eff2 * (b.eu[1] * b.eu[1] + b.ev[1] * b.ev[1]) + 1e-18;
        b.isx = 1.0 / std::sqrt(b.cov.xx);
        b.isy = 1.0 / std::sqrt(b.cov.yy);
        float layer[kMaxLayers] = {0, 0};
        sc.layers_at(h.x, h.y, 3u, layer);
        typename Scene::Prep prep;
        sc.prepare(h, 1e9, b, prep);  // no tile to cull against: every part of the scene
        store(sc.edge_pixel(h, b, layer, prep), k, plane, false);
      }
    }
  }

  void store(const Rgb& v, int k, std::size_t plane, bool grey) noexcept {
    if (C == 1) {
      lin[static_cast<std::size_t>(k)] = (v.r + v.g + v.b) * (1.0f / 3.0f);
    } else if (grey) {
      lin[static_cast<std::size_t>(k)] = v.r;
    } else {
      lin[static_cast<std::size_t>(k)] = v.r;
      lin[static_cast<std::size_t>(k) + plane] = v.g;
      lin[static_cast<std::size_t>(k) + 2 * plane] = v.b;
    }
  }

  std::uint8_t* out_row(std::span<std::uint8_t> out, int x, int y) const noexcept {
    const std::size_t bpp = C == 1 ? 1 : (format == PixelFormat::kYuyv ? 2 : 3);
    return out.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(W) +
                         static_cast<std::size_t>(x)) *
                            bpp;
  }

  // ---- the sensor chain (sensor.cpp's encode), in two stages ----------------------------------
  //
  // 1. Linear radiance → DN before rounding and the noise σ there: the ADC (12 bits, clipped at
  //    full scale and counted), the camera's curve. A linear curve (γ = 1) is computed, four
  //    pixels at a time; any other is looked up in the SensorChain's tables.
  // 2. DN and σ → the 8-bit codes of a grey pixel row with shot + read noise, in the camera's
  //    format. A YUYV camera's grey pixels (R = G = B before noise: everything but the lights)
  //    get their luma and chroma noise at once — Y from the three channels' weighted noise, U
  //    and V from the pair's — instead of three noisy channels each.
  // Coloured tiles (the lights) go through the full per-channel path (encode_colour).

  void to_dn(const float* v, int n, double gain, float* __restrict dn, float* __restrict sg,
             std::uint32_t& clipped) const noexcept {
    std::uint32_t clip = 0;
    if (linear_curve) {
      const float g = static_cast<float>(gain);
      const float clip_at = (SensorChain::kAdcLevels - 0.5f) / (SensorChain::kAdcLevels - 1);
      const float x_min = 0.5f / (SensorChain::kAdcLevels - 1);
      for (int i = 0; i < n; ++i) {
        const float raw = v[i] * g;
        clip += raw >= clip_at ? 1u : 0u;
        const float x = std::min(std::max(raw, 0.0f), 1.0f);
        dn[i] = 255.0f * x;
        sg[i] = std::sqrt(read2 + shot_dn2 * std::max(x, x_min));
      }
    } else {
      const float scale =
          static_cast<float>(gain) * static_cast<float>(SensorChain::kAdcLevels - 1);
      const float* enc = sensor.dn_of_level();
      const float* sig = sensor.sigma_of_level();
      for (int i = 0; i < n; ++i) {
        const int level = adc_level(v[i], scale, clip);
        dn[i] = enc[level];
        sg[i] = sig[level];
      }
    }
    clipped += clip;
  }

  static int adc_level(float v, float scale, std::uint32_t& clipped) noexcept {
    float level_f = v * scale + 0.5f;
    level_f = level_f > 0.0f ? level_f : 0.0f;
    const bool clip = level_f >= static_cast<float>(SensorChain::kAdcLevels);
    clipped += clip ? 1u : 0u;
    return clip ? SensorChain::kAdcLevels - 1 : static_cast<int>(level_f);
  }

  // One row of grey pixels; `nz` holds 3·kT samples for it.
  void grey_row(const float* __restrict dn, const float* __restrict sg, int tw, bool noisy,
                const float* __restrict nz, std::uint8_t* __restrict o) const noexcept {
    const float on = noisy ? 1.0f : 0.0f;
    if (C == 1 && tw == kT) {
      for (int i = 0; i < kT; ++i) {
        const int q = static_cast<int>(dn[i] + on * sg[i] * nz[i] + 256.5f) - 256;
        o[i] = static_cast<std::uint8_t>(std::min(std::max(q, 0), 255));
      }
      return;
    }
    if (C == 1 || format == PixelFormat::kRgb24) {
      for (int c = 0; c < C; ++c) {
        std::uint8_t codes[kT];
        const float* n = nz + c * kT;
        for (int i = 0; i < tw; ++i) {
          // Round half up and clamp to 0..255 (the +256 keeps the truncation a floor).
          const int q = static_cast<int>(dn[i] + on * sg[i] * n[i] + 256.5f) - 256;
          codes[i] = static_cast<std::uint8_t>(std::min(std::max(q, 0), 255));
        }
        for (int i = 0; i < tw; ++i) {
          o[i * C + c] = codes[i];
        }
      }
      return;
    }
    // BT.601 weights on three independent channel noises: luma 66, 129, 25 → √21622; a pair's
    // chroma −38, −74, 112 → √19464 and 112, −94, −18 → √21704 per unit σ of each pixel.
    const float ky = 147.0442f * on, ku = 139.5134f * on, kv = 147.3228f * on;
    const float* ny = nz;
    const float* nc = nz + kT;
    std::uint8_t yc[kT]{}, uv[kT]{};  // (zeroed: i686 GCC -O3 cannot see every slot written)
    // floor(q / 256) as a truncation of a positive number (the offset is taken off after).
    for (int i = 0; i < tw; ++i) {
      const int y = static_cast<int>((220.0f * dn[i] + ky * sg[i] * ny[i] + (128.0f + 65536.0f)) *
                                     (1.0f / 256.0f)) -
                    240;
      yc[i] = static_cast<std::uint8_t>(std::min(std::max(y, 16), 235));
    }
    for (int i = 0; i + 1 < tw; i += 2) {
      const float pair = std::sqrt(sg[i] * sg[i] + sg[i + 1] * sg[i + 1]);
      // floor((q + 256) / 512) + 128, the 128 from the offset (65536 / 512).
      const int u = static_cast<int>((ku * pair * nc[i] + (256.0f + 65536.0f)) * (1.0f / 512.0f));
      const int w =
          static_cast<int>((kv * pair * nc[i + 1] + (256.0f + 65536.0f)) * (1.0f / 512.0f));
      uv[i] = static_cast<std::uint8_t>(std::min(std::max(u, 16), 240));
      uv[i + 1] = static_cast<std::uint8_t>(std::min(std::max(w, 16), 240));
    }
    for (int i = 0; i < tw; ++i) {
      o[2 * i] = yc[i];
      o[2 * i + 1] = uv[i];
    }
  }

  void encode_tile(int x0, int y0, int tw, int th, double gain, bool noisy, const float* nz,
                   bool grey, std::span<std::uint8_t> out, std::uint32_t& clipped) noexcept {
    if (grey || C == 1) {
      float dn[kT], sg[kT];
      for (int j = 0; j < th; ++j) {
        to_dn(&lin[static_cast<std::size_t>(j) * kT], tw, gain, dn, sg, clipped);
        grey_row(dn, sg, tw, noisy, nz + static_cast<std::size_t>(j) * 3 * kT,
                 out_row(out, x0, y0 + j));
      }
      return;
    }
    encode_colour(x0, y0, tw, th, gain, noisy, nz, out, clipped);
  }

  // Three channels per pixel with their own noise, then the format (sensor.cpp's encode).
  void encode_colour(int x0, int y0, int tw, int th, double gain, bool noisy, const float* nz,
                     std::span<std::uint8_t> out, std::uint32_t& clipped) const noexcept {
    const float scale = static_cast<float>(gain) * static_cast<float>(SensorChain::kAdcLevels - 1);
    const float* enc = sensor.dn_of_level();
    const float* sig = sensor.sigma_of_level();
    const std::size_t plane = static_cast<std::size_t>(kT) * kT;
    std::size_t idx = 0;
    std::uint8_t codes[3 * kT];
    for (int j = 0; j < th; ++j) {
      for (int i = 0; i < tw; ++i) {
        for (int c = 0; c < 3; ++c) {
          const float v = lin[static_cast<std::size_t>(c) * plane +
                              static_cast<std::size_t>(j) * kT + static_cast<std::size_t>(i)];
          const int level = adc_level(v, scale, clipped);
          float dn = enc[level];
          if (noisy) {
            dn += sig[level] * nz[idx++];
          }
          int q = static_cast<int>(dn + 256.5f) - 256;
          q = q < 0 ? 0 : (q > 255 ? 255 : q);
          codes[i * 3 + c] = static_cast<std::uint8_t>(q);
        }
      }
      std::uint8_t* o = out_row(out, x0, y0 + j);
      if (format == PixelFormat::kRgb24) {
        std::copy(codes, codes + 3 * tw, o);
      } else {
        for (int x = 0; x + 1 < tw; x += 2) {
          const std::uint8_t* p = &codes[x * 3];
          const int r2 = p[0] + p[3], g2 = p[1] + p[4], b2 = p[2] + p[5];
          o[0] = bt601_y(p[0], p[1], p[2]);
          o[1] = bt601_u_pair(r2, g2, b2);
          o[2] = bt601_y(p[3], p[4], p[5]);
          o[3] = bt601_v_pair(r2, g2, b2);
          o += 4;
        }
      }
    }
  }

  RenderStats render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
    check(req);
    refuse(out.size() != deckhand::frame_bytes(format, W, H),
           "loop renderer: the output buffer does not have the frame's size");
    if (texture.seed() != req.scene_seed) {
      texture.regenerate(req.scene_seed);
    }
    const FrameGeometry g =
        loop_geometry(compose(req.target_from_body, req.mount.body_from_camera));
    if (req.target_from_body_end) {
      const Pose start = interpolate(req.target_from_body, *req.target_from_body_end, -1.0);
      const FrameGeometry g0 = loop_geometry(compose(start, req.mount.body_from_camera));
      const FrameGeometry g1 =
          loop_geometry(compose(*req.target_from_body_end, req.mount.body_from_camera));
      hit_nodes(g, &g0, &g1);
    } else {
      hit_nodes(g, nullptr, nullptr);
    }
    Xoshiro256 rng(mix64(req.seed ^ 0x6c6f6f7066ULL));
    RenderStats st;
    st.time_samples = 1;
    std::uint32_t clipped = 0;
    if (target.is_moire()) {
      const MoireShader s = moire_shader(req, g);
      render_tiles(MoireScene{&s, &cdf, &sin_table}, g, req.exposure_gain, req.noise, rng, out,
                   clipped);
    } else {
      const HShader s = h_shader(req, g);
      NestedHShader n{};
      if (target.is_nested()) {
        n = nested_h_shader(s, *target.inner);
      }
      render_tiles(HScene{&s, &cdf, &sin_table, target.is_nested() ? &n : nullptr}, g,
                   req.exposure_gain, req.noise, rng, out, clipped);
    }
    st.saturated_values = clipped;
    return st;
  }
};

bool LoopRenderer::supports(const TargetFile& target) noexcept {
  // H-1N's inner H is drawn here too; MT-1N's inner cell by the full renderer only.
  return target.is_h_marker() || (target.is_moire() && !target.is_nested());
}

LoopRenderer::LoopRenderer(const CameraFile& camera, const TargetFile& target)
    : impl_(std::make_unique<Impl>(camera, target)) {}

LoopRenderer::~LoopRenderer() = default;

RenderStats LoopRenderer::render_into(const RenderRequest& req, std::span<std::uint8_t> out) {
  return impl_->render_into(req, out);
}

std::size_t LoopRenderer::frame_bytes() const noexcept {
  return deckhand::frame_bytes(impl_->format, impl_->W, impl_->H);
}

std::uint32_t LoopRenderer::interior_tiles() const noexcept {
  return impl_->interior_tiles;
}

std::uint32_t LoopRenderer::tiles() const noexcept {
  return static_cast<std::uint32_t>(impl_->NX * impl_->NY);
}

}  // namespace deckhand::render
