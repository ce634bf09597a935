#include "vision/moire/phase_dft.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace deckhand::moire {

namespace {

// Shifts a group of values right by a common amount so the largest fits in `bits` bits;
// products of two such groups then fit an int64.
struct Scaled {
  std::int64_t v[3];
};
Scaled scale_group(std::int64_t a, std::int64_t b, std::int64_t c, int bits) noexcept {
  const int have = std::max({significant_bits(a), significant_bits(b), significant_bits(c)});
  const int shift = have > bits ? have - bits : 0;
  return {{a >> shift, b >> shift, c >> shift}};
}

// Minimum Gram conditioning for a valid fit: below this the window spans too little of a fringe
// (or the twiddles barely move) and the phase is not determined.
constexpr double kMinConditioning = 0.02;

}  // namespace

FixedPhaseResult solve_phase_fixed(const DftSums& s, DcHandling dc) noexcept {
  FixedPhaseResult r;
  if (s.n < 4) {
    return r;
  }
  if (dc == DcHandling::kNone) {
    r.phase_turns = cordic_atan2_turns(-s.svs, s.svc);
    r.valid = s.svc != 0 || s.svs != 0;
    return r;
  }
  // Centred sums: X' = X - ΣxΣy/N. |Σv·Σc| < 2^15·2^14·2^15·2^14 for N <= 2^14: no overflow.
  const std::int64_t svc = s.svc - (s.sv * s.sc) / s.n;
  const std::int64_t svs = s.svs - (s.sv * s.ss) / s.n;
  if (dc == DcHandling::kMeanRemoval) {
    r.phase_turns = cordic_atan2_turns(-svs, svc);
    r.valid = svc != 0 || svs != 0;
    return r;
  }
  const std::int64_t scc = s.scc - (s.sc * s.sc) / s.n;
  const std::int64_t sss = s.sss - (s.ss * s.ss) / s.n;
  const std::int64_t scs = s.scs - (s.sc * s.ss) / s.n;
  const Scaled g = scale_group(scc, sss, scs, 30);
  const Scaled v = scale_group(svc, svs, 0, 30);
  // [bc bs]ᵀ = G⁻¹ [svc svs]ᵀ with bc = A cos φ, bs = -A sin φ; det(G) > 0 drops out of atan2.
  const std::int64_t y = g.v[2] * v.v[0] - g.v[0] * v.v[1];  // det·A sin φ
  const std::int64_t x = g.v[1] * v.v[0] - g.v[2] * v.v[1];  // det·A cos φ
  r.phase_turns = cordic_atan2_turns(y, x);
  const double gc = static_cast<double>(g.v[0]), gs = static_cast<double>(g.v[1]),
               gx = static_cast<double>(g.v[2]);
  const double half_trace = 0.5 * (gc + gs);
  r.valid = half_trace > 0 && (gc * gs - gx * gx) / (half_trace * half_trace) >= kMinConditioning &&
            (x != 0 || y != 0);
  return r;
}

FitQuality fit_quality(const DftSums& s) noexcept {
  FitQuality q;
  if (s.n < 4) {
    return q;
  }
  const double n = static_cast<double>(s.n);
  const double sv = static_cast<double>(s.sv), sc = static_cast<double>(s.sc),
               ss = static_cast<double>(s.ss);
  const double svc = static_cast<double>(s.svc) - sv * sc / n;
  const double svs = static_cast<double>(s.svs) - sv * ss / n;
  const double scc = static_cast<double>(s.scc) - sc * sc / n;
  const double sss = static_cast<double>(s.sss) - ss * ss / n;
  const double scs = static_cast<double>(s.scs) - sc * ss / n;
  const double det = scc * sss - scs * scs;
  const double half_trace = 0.5 * (scc + sss);
  q.conditioning = half_trace > 0 ? det / (half_trace * half_trace) : 0.0;
  if (!(det > 0)) {
    q.mean = sv / n;
    return q;
  }
  const double bc = (sss * svc - scs * svs) / det;
  const double bs = (scc * svs - scs * svc) / det;
  q.amplitude = std::sqrt(bc * bc + bs * bs) * kQ15One;
  q.mean = (sv - bc * sc - bs * ss) / n;
  // RSS = Σ(v - v̄)² - βᵀ X'ᵀ v for the centred fit.
  const double svv = static_cast<double>(s.svv) - sv * sv / n;
  const double rss = std::max(0.0, svv - bc * svc - bs * svs);
  q.residual_rms = std::sqrt(rss / n);
  // Phase 1σ for white noise: var(bc, bs) = σ²·G⁻¹ (G the centred Gram matrix), taken across
  // the phasor; it grows as the window's phase span shrinks, which σ/(A·√(n/2)) ignores.
  const double b2 = bc * bc + bs * bs;
  if (b2 > 0 && n > 3) {
    const double var = rss / (n - 3.0);
    const double quad = (bs * bs * sss + 2.0 * bs * bc * scs + bc * bc * scc) / det;
    q.phase_sigma_rad = std::sqrt(var * quad / b2) / std::sqrt(b2);
  }
  return q;
}

void DftSumsF::add(double v, double theta_rad) noexcept {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  n += 1;
  sv += v;
  svv += v * v;
  svc += v * c;
  svs += v * s;
  sc += c;
  ss += s;
  scc += c * c;
  sss += s * s;
  scs += c * s;
}

void DftSumsF::add(const DftSumsF& o) noexcept {
  n += o.n;
  sv += o.sv;
  svv += o.svv;
  svc += o.svc;
  svs += o.svs;
  sc += o.sc;
  ss += o.ss;
  scc += o.scc;
  sss += o.sss;
  scs += o.scs;
}

double solve_phase_double(const DftSumsF& s, DcHandling dc) noexcept {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.n < 4) {
    return nan;
  }
  if (dc == DcHandling::kNone) {
    return std::atan2(-s.svs, s.svc);
  }
  const double svc = s.svc - s.sv * s.sc / s.n;
  const double svs = s.svs - s.sv * s.ss / s.n;
  if (dc == DcHandling::kMeanRemoval) {
    return std::atan2(-svs, svc);
  }
  const double scc = s.scc - s.sc * s.sc / s.n;
  const double sss = s.sss - s.ss * s.ss / s.n;
  const double scs = s.scs - s.sc * s.ss / s.n;
  const double det = scc * sss - scs * scs;
  const double half_trace = 0.5 * (scc + sss);
  if (!(half_trace > 0) || det / (half_trace * half_trace) < kMinConditioning) {
    return nan;
  }
  return std::atan2(scs * svc - scc * svs, sss * svc - scs * svs);
}

}  // namespace deckhand::moire
