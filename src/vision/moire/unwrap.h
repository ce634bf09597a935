#pragma once
// Phase unwrapping: the paper's coarse/fine rule (§III.A) and temporal tracking.
//
// The paper measures the phase φ at each window's start and needs the integer n of eq. 10, the
// number of fringes between the grating start and the camera. Its rule: take the fine n that
// continues the previous frame; if the fine position then differs from the coarse position by
// more than what half a fine fringe (π of fine phase) means, the fine n is wrong — recompute it
// from the coarse position and round. PaperUnwrapper implements exactly that for one axis, with
// a constant-velocity prediction for the temporal step and, when there is no history, the
// lights' position estimate seeding the coarse n.
//
// Value types; thread-bound to the estimator that owns them; no allocation.
#include <cstdint>

#include "vision/moire/refraction.h"

namespace deckhand::moire {

// The integer k that makes measured + 2πk closest to predicted.
int nearest_wrap(double predicted_rad, double measured_rad) noexcept;

// Eq. 10 with exact refraction: the camera's coordinate along the window axis from the phase at
// the window start. `other_slope` is the start ray's slope across the axis (from the pose);
// `altitude_m` is h. NaN when the phase is beyond what any ray can produce.
double eq10_position(const WindowOptics& optics, double start_m, double start_phase_rad,
                     double other_slope, double altitude_m) noexcept;

// Inverse of eq10_position: the unwrapped start phase a camera at `position_m` would see.
double eq10_phase(const WindowOptics& optics, double start_m, double position_m, double other_slope,
                  double altitude_m) noexcept;

struct PaperAxisInput {
  bool fine_valid = false;
  bool coarse_valid = false;
  double fine_phase_rad = 0;    // wrapped φ at the fine window's start
  double coarse_phase_rad = 0;  // wrapped φ at the coarse window's start
  double fine_other_slope = 0;
  double coarse_other_slope = 0;
  double altitude_m = 0;
  double seed_position_m = 0;  // lights' estimate, used when there is no history
  std::int64_t t_ns = 0;
};

struct PaperAxisResult {
  bool valid = false;
  double position_m = 0;  // eq. 10 (fine when possible, else coarse)
  int fine_wrap = 0;      // n of eq. 10 for the fine window
  int coarse_wrap = 0;
  bool from_coarse = false;   // the fine window was unusable
  bool disagreement = false;  // the tracked fine n broke the π rule and was recomputed
};

class PaperUnwrapper {
 public:
  PaperUnwrapper(const WindowOptics& fine, double fine_start_m, const WindowOptics& coarse,
                 double coarse_start_m);
  PaperAxisResult update(const PaperAxisInput& in) noexcept;
  void reset() noexcept { have_history_ = false; }

 private:
  WindowOptics fine_;
  WindowOptics coarse_;
  double fine_start_m_;
  double coarse_start_m_;
  bool have_history_ = false;
  double last_position_m_ = 0;
  double velocity_mps_ = 0;
  std::int64_t last_t_ns_ = 0;
};

}  // namespace deckhand::moire
