#pragma once
// Single-point DFT of a fringe signal against a known reference phase, in fixed point, plus the
// double-precision reference it is tested against.
//
// Model: v_j ≈ a + A·cos(θ_j + φ), θ_j the reference phase of sample j (the fringe phase the
// current pose predicts), φ the unknown offset we want. The integer accumulators are additive
// over samples, so a window is summed segment by segment and bad segments are left out.
//
// DC handling (measured in docs/moire.md, "DC leak"):
//   kNone          φ = arg Σ v e^{-iθ}             — the paper's plain single-point DFT
//   kMeanRemoval   φ = arg Σ (v - v̄) e^{-iθ}
//   kLeastSquares  a, A cos φ, A sin φ fitted jointly (centred references + the 2×2 Gram
//                  correction): exact for any number of fringes, including less than one.
//
// Value types and free functions; reentrant.
#include <cstdint>

#include "vision/moire/fixed_point.h"

namespace deckhand::moire {

enum class DcHandling : std::uint8_t { kNone, kMeanRemoval, kLeastSquares };

// Integer sums over samples v (linear intensity, < 2^15) and Q15 twiddles c = cos θ, s = sin θ.
// Overflow-free for up to 16384 samples per instance.
struct DftSums {
  std::int64_t n = 0, sv = 0, svv = 0, svc = 0, svs = 0, sc = 0, ss = 0, scc = 0, sss = 0, scs = 0;

  void add(std::int32_t v, Turns theta) noexcept {
    const std::int64_t c = cos_q15(theta), s = sin_q15(theta);
    n += 1;
    sv += v;
    svv += std::int64_t{v} * v;
    svc += v * c;
    svs += v * s;
    sc += c;
    ss += s;
    scc += c * c;
    sss += s * s;
    scs += c * s;
  }
  void add(const DftSums& o) noexcept {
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
};

struct FixedPhaseResult {
  std::int32_t phase_turns = 0;  // φ, signed turns (2^31 = π)
  bool valid = false;            // enough samples and enough phase span for the fit
};

// The fixed-point solve: integer centring and Gram correction, CORDIC arctangent.
FixedPhaseResult solve_phase_fixed(const DftSums& s, DcHandling dc) noexcept;

// Fit figures in sample units, from the same integer sums (double arithmetic, for thresholds
// and the CSV only).
struct FitQuality {
  double mean = 0;             // a
  double amplitude = 0;        // A
  double residual_rms = 0;     // RMS of v - fit
  double conditioning = 0;     // det(Gram)/(trace/2)²: 1 for whole fringes, → 0 for tiny spans
  double phase_sigma_rad = 0;  // 1σ of φ for independent samples (residual through the Gram)
};
FitQuality fit_quality(const DftSums& s) noexcept;

// Double-precision reference: the same three estimators on exact samples and exact twiddles.
struct DftSumsF {
  double n = 0, sv = 0, svv = 0, svc = 0, svs = 0, sc = 0, ss = 0, scc = 0, sss = 0, scs = 0;
  void add(double v, double theta_rad) noexcept;
  void add(const DftSumsF& o) noexcept;
};
// φ in (-π, π]; NaN when the fit is not determined.
double solve_phase_double(const DftSumsF& s, DcHandling dc) noexcept;

}  // namespace deckhand::moire
