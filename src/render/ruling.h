#pragma once
// Transmission of a pair of identical Ronchi rulings (square wave, 50 % duty) one behind the
// other, averaged over a sub-pixel's footprint, in closed form.
//
// In units of the ruling period, the top ruling is clear where u is within ±1/4 of an integer
// (SPEC §3: opaque where cos(2πu) < 0) and the bottom ruling, seen along the refracted ray, is
// clear where u + φ is. Their product is a pulse train of period 1, pulse width
// w = 1/2 − |φ − round(φ)| centred at c = −(φ − round(φ))/2: the moiré fringe is the slow
// variation of w with φ. A sub-pixel's footprint projects onto u as the sum of two uniform
// spreads of widths a and b (the projected sub-pixel edges), i.e. a trapezoidal weight, and
// the pulse train integrates against that weight with its second antiderivative. Holding φ
// constant across one footprint is exact to the fringe's own curvature (~3 % of a period per
// footprint at the finest ruling and lowest altitude).
//
// A pixel does not see that box average directly: the lens blurs first, then the pixel samples.
// The renderer applies the PSF to the sampled image, which is right for everything below the
// pixel Nyquist frequency but would let a carrier above it alias with almost no attenuation
// (a fine ruling at 0.5 m has a 1.2 px period). ruling_pair_filtered() therefore writes the
// pulse train as its Fourier series, drops harmonics the optics remove (PSF response < 1e-4),
// and scales each harmonic above Nyquist by exp(−2π²σ²(|f|² − |f_alias|²)): after the image-
// space PSF acts on its alias, that harmonic carries exactly the attenuation the lens gives it.
//
// Reentrant (pure functions).
#include <cmath>

#include "render/det_math.h"

namespace deckhand::render {

namespace ruling_detail {

// Antiderivatives of the pulse train with pulses on [0, w] + k (origin at a pulse's start).
inline double F1(double v, double w) noexcept {
  const double n = det::floor_fast(v);
  const double r = v - n;
  return n * w + (r < w ? r : w);
}
inline double F2(double v, double w) noexcept {
  const double n = det::floor_fast(v);
  const double r = v - n;
  const double g = r <= w ? 0.5 * r * r : w * r - 0.5 * w * w;
  return 0.5 * w * n * (n - 1.0) + n * (w - 0.5 * w * w) + n * w * r + g;
}

}  // namespace ruling_detail

// Mean transmission (0 … 0.5) of the ruling pair over a footprint centred at u (periods) with
// projected widths a and b (periods, >= 0); phi = bottom ruling's apparent shift (periods).
inline double ruling_pair_transmission(double u, double phi, double a, double b) noexcept {
  using ruling_detail::F1;
  using ruling_detail::F2;
  const double pw = phi - det::floor_fast(phi + 0.5);  // in [-1/2, 1/2)
  const double w = 0.5 - std::fabs(pw);
  if (w <= 0.0) {
    return 0.0;
  }
  const double c = -0.5 * pw;
  double v = u - (c - 0.5 * w);
  v -= det::floor_fast(v);  // the integral is invariant under whole-period shifts: keep v small
  if (a < b) {
    const double t = a;
    a = b;
    b = t;
  }
  const double ha = 0.5 * a, hb = 0.5 * b;
  if (a * b > 1e-10) {
    const double s =
        F2(v + ha + hb, w) - F2(v + ha - hb, w) - F2(v - ha + hb, w) + F2(v - ha - hb, w);
    return s / (a * b);
  }
  if (a > 1e-7) {
    return (F1(v + ha, w) - F1(v - ha, w)) / a;
  }
  const double r = v - det::floor_fast(v);
  return r < w ? 1.0 : 0.0;
}

namespace ruling_detail {
// exp(−x) on [0, 10] by linear interpolation in a 4096-entry table (relative error < 1e-6):
// the alias correction needs it per sub-pixel, where det::exp would dominate the cost.
struct NegExpTable {
  static constexpr int kN = 4096;
  static constexpr double kMax = 10.0;
  double v[kN + 2];
  NegExpTable() noexcept {
    for (int i = 0; i <= kN + 1; ++i) {
      v[i] = det::exp(-kMax * i / kN);
    }
  }
};
inline const NegExpTable& neg_exp_table() noexcept {
  static const NegExpTable t;
  return t;
}
inline double neg_exp(double x) noexcept {
  if (!(x < NegExpTable::kMax)) {
    return 0.0;  // below 4.6e-5: beyond the harmonics the ruling model keeps anyway
  }
  const double* v = neg_exp_table().v;
  const double f = x * (NegExpTable::kN / NegExpTable::kMax);
  const int i = static_cast<int>(f);
  const double t = f - i;
  return v[i] + t * (v[i + 1] - v[i]);
}
}  // namespace ruling_detail

// One step of the recurrence x_{n+1} = 2cos(θ)·x_n − x_{n−1} that gives cos(nθ) and sin(nθ)
// from their first two terms, with c = cos(θ): (prev, cur) ← (cur, next).
inline void harmonic_step(double c, double& prev, double& cur) noexcept {
  const double next = 2.0 * c * cur - prev;
  prev = cur;
  cur = next;
}

// The optics the carrier sees, fixed per frame.
struct RulingOptics {
  double psf_sigma_px = 0;
  int supersample = 1;
  // Below this PSF σ the closed-form box average (with its true aliasing) is used as is.
  static constexpr double kSharpSigmaPx = 0.3;
  double cut2 = 0;            // |f|² [cycles²/px²] above which a harmonic is invisible
  double two_pi2_sigma2 = 0;  // 2π²σ²
  // No image-space PSF follows (the loop renderer, loop_renderer.h): every harmonic carries the
  // lens's whole attenuation exp(−2π²σ²|f|²) here, below Nyquist as above it.
  bool lens_only = false;

  RulingOptics() = default;
  RulingOptics(double sigma_px, int s) : psf_sigma_px(sigma_px), supersample(s) {
    two_pi2_sigma2 = 2.0 * 3.14159265358979323846 * 3.14159265358979323846 * sigma_px * sigma_px;
    // exp(−2π²σ²|f|²) < 1e-4  ⇔  |f|² > ln(1e4) / (2π²σ²)
    cut2 = sigma_px > 0 ? 9.210340371976184 / two_pi2_sigma2 : 0;
  }
  bool sharp() const noexcept { return psf_sigma_px < kSharpSigmaPx; }
};

// Mean transmission of the ruling pair over a sub-pixel footprint, prefiltered for the optics
// (see the top of this file); slightly outside [0, 1/2] where the truncated series overshoots. a,
// b: footprint widths in periods along the two sub-pixel steps.
inline double ruling_pair_filtered(double u, double phi, double a, double b,
                                   const RulingOptics& o) noexcept {
  if (o.sharp()) {
    return ruling_pair_transmission(u, phi, a, b);
  }
  const double pw = phi - det::floor_fast(phi + 0.5);
  const double w = 0.5 - std::fabs(pw);
  if (w <= 0.0) {
    return 0.0;
  }
  // First harmonic's frequency in cycles per pixel along the image axes.
  const double fx = o.supersample * a, fy = o.supersample * b;
  const double f2 = fx * fx + fy * fy;
  if (f2 >= o.cut2) {
    return w;  // the lens removes every harmonic: only the fringe (the mean) is left
  }
  int n_max = static_cast<int>(std::sqrt(o.cut2 / f2));
  if (o.lens_only) {
    n_max = n_max < 64 ? n_max : 64;  // beyond that the harmonics' amplitudes are below 1 %
  } else if (n_max > 16) {
    // A coarse, well-resolved carrier: nothing near Nyquist survives, the box average is exact.
    return ruling_pair_transmission(u, phi, a, b);
  }
  const double c = -0.5 * pw;
  double s_t = 0, c_t = 0, s_w = 0, c_w = 0, s_a = 0, c_a = 0, s_b = 0, c_b = 0;
  det::sincos_pi(2.0 * (u - c), s_t, c_t);
  det::sincos_pi(w, s_w, c_w);
  det::sincos_pi(a, s_a, c_a);
  det::sincos_pi(b, s_b, c_b);
  constexpr double kPiLocal = 3.14159265358979323846;
  // cos(nθ), sin(nπw), sin(nπa), sin(nπb) by the recurrence (harmonic_step).
  double cos_n1 = 1.0, cos_n = c_t;
  double sw_n1 = 0.0, sw_n = s_w;
  double sa_n1 = 0.0, sa_n = s_a;
  double sb_n1 = 0.0, sb_n = s_b;
  double t = w;
  for (int n = 1; n <= n_max; ++n) {
    const double dn = static_cast<double>(n);
    const double amp = 2.0 * sw_n / (kPiLocal * dn);
    const double box_a = a > 1e-9 ? sa_n / (kPiLocal * dn * a) : 1.0;
    const double box_b = b > 1e-9 ? sb_n / (kPiLocal * dn * b) : 1.0;
    double k = 1.0;
    const double fxn = dn * fx, fyn = dn * fy;
    if (o.lens_only) {
      k = ruling_detail::neg_exp(o.two_pi2_sigma2 * (fxn * fxn + fyn * fyn));
    } else if (fxn > 0.5 || fyn > 0.5) {
      const double ax = fxn - det::floor_fast(fxn + 0.5), ay = fyn - det::floor_fast(fyn + 0.5);
      k = ruling_detail::neg_exp(o.two_pi2_sigma2 *
                                 ((fxn * fxn + fyn * fyn) - (ax * ax + ay * ay)));
    }
    t += amp * cos_n * box_a * box_b * k;
    harmonic_step(c_t, cos_n1, cos_n);
    harmonic_step(c_w, sw_n1, sw_n);
    harmonic_step(c_a, sa_n1, sa_n);
    harmonic_step(c_b, sb_n1, sb_n);
  }
  // Not clamped: the kept harmonics overshoot (Gibbs) where the dropped ones would have
  // cancelled; the image-space PSF that follows removes the overshoot with them. Clamping here
  // would bias the fringe.
  return t;
}

}  // namespace deckhand::render
