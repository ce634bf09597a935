#pragma once
// The loop renderer's closed-form optics (loop_renderer.h), internal to it: the pixel's blur in
// the target plane (aperture, lens PSF and the exposure's motion as one Gaussian), Φ and the
// blurred indicator of an interval under it, a sin/cos table, and the moiré window's ruling over
// one tile (ruling.h's lens-only series with what is constant across the tile worked out once).
// The scenes (loop_scenes.h) shade their boundaries and windows with these.
//
// Header-only: included by loop_renderer.cpp alone, whose compile options (-O3,
// -fno-trapping-math) vectorise the per-pixel loops. Tables built with det_math: the same bits
// on every architecture. Read-only after construction; reentrant.
#include <algorithm>
#include <array>
#include <cmath>

#include "render/det_math.h"
#include "render/loop_renderer.h"
#include "render/ruling.h"
#include "render/shaders.h"

namespace deckhand::render::loop {

constexpr int kT = LoopRenderer::kTile;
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

// The pixel's blur in the target plane: Σ = σ²(eu euᵀ + ev evᵀ) + Δ Δᵀ / 12.
struct Cov2 {
  double xx = 0, xy = 0, yy = 0;
  double along(double nx, double ny) const noexcept {
    return nx * nx * xx + 2.0 * nx * ny * xy + ny * ny * yy;
  }
};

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
    return series(w, c_t, s_w, c_w);
  }

  // The pulse train's mean w plus its harmonics 1 … n_max at their tile weights: cos(nθ) from
  // c_t = cos θ (θ = 2π(u − c)), sin(nπw) from s_w, c_w (sin πw, cos πw).
  double series(double w, double c_t, double s_w, double c_w) const noexcept {
    double cos_n1 = 1.0, cos_n = c_t, sw_n1 = 0.0, sw_n = s_w, t = w;
    for (int n = 1; n <= n_max; ++n) {
      t += weight[n] * sw_n * cos_n;
      harmonic_step(c_t, cos_n1, cos_n);
      harmonic_step(c_w, sw_n1, sw_n);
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
      const double acc = series(w, c_t, s_w, c_w);
      t[i] = w > 0.0 ? acc : 0.0;
    }
    for (int i = 0; i < n; ++i) {
      out[i] = scale * static_cast<float>(t[i]);
    }
  }
};

}  // namespace deckhand::render::loop
