#pragma once
// One window's fringe phase from its segment sums, robust to occlusion and clipping.
//
// All sampled segments are fitted together; a segment whose own residual against that fit is
// far above the window's median (an occluder, a glint, a stray edge) is dropped and the rest
// refitted, twice. Mostly clipped segments are dropped up front. The phase itself is the
// fixed-point solve of the kept sums; the figures that decide validity are doubles computed
// from the same integers.
//
// Value types and free functions; reentrant; no allocation.
#include <array>
#include <cstdint>

#include "vision/moire/phase_dft.h"
#include "vision/moire/window_sampler.h"

namespace deckhand::moire {

struct WindowPhaseSettings {
  DcHandling dc = DcHandling::kLeastSquares;
  double outlier_factor = 3.0;            // × median segment residual
  double min_kept_fraction = 0.5;         // of the segments inside the image
  double max_saturated_fraction = 0.875;  // of a segment's samples (clipped ones are skipped)
  double min_snr = 4.0;                   // fringe amplitude / residual RMS
  double min_conditioning = 0.1;          // the kept samples must span enough of a fringe
};

struct WindowPhase {
  bool valid = false;
  std::int32_t phase_turns = 0;  // φ0: measured fringe phase minus the plan's reference
  double phase_rad = 0;
  double amplitude = 0;
  double residual_rms = 0;
  double sigma_rad = 0;        // phase 1σ for white noise, from the fit's residual and Gram
  double block_sigma_rad = 0;  // the spread of fringe-long block phases (standard error)
  double conditioning = 0;
  int segments_total = 0;
  int segments_inside = 0;
  int segments_kept = 0;
  int segments_saturated = 0;
  bool occluded = false;   // segments dropped as outliers
  bool saturated = false;  // clipped samples were left out (segments dropped if mostly clipped)
  bool partial = false;    // part of the window is out of the image
  std::array<bool, kMaxSegments> kept{};
};

void measure_window_phase(const WindowPlan& plan, const SegmentSums& sums,
                          const WindowPhaseSettings& settings, WindowPhase* out) noexcept;

// The double reference on exactly the segments `phase` kept; NaN when undetermined.
double reference_window_phase(const WindowPlan& plan, const SegmentSumsF& sums,
                              const WindowPhase& phase, DcHandling dc) noexcept;

}  // namespace deckhand::moire
