#pragma once
// Estimator settings: the [moire] table of the daemon config (`deckhand replay --config`).
// Defaults are the measured best choices (docs/moire.md); every key is optional.
//
//   [moire]
//   mode = "moire"               # moire | lights-only (the PnP baseline)
//   channel = "band-sum"         # band-sum | luma | green (RGB24; YUYV and GREY use Y)
//   linearize_gamma = true       # undo the camera's output gamma before the DFT
//   dc = "least-squares"         # none | mean-removal | least-squares
//   refraction = "exact"         # exact | small-angle (the paper's k)
//   lines_per_window = 6
//   sample_spacing_px = 1.2
//   edge_margin_px = 3.0
//   tracking = true              # search the previous frame's region first
//   max_speed_m_s = 3.0          # history's validity (vision/motion_bounds.h)
//   max_angular_rate_deg_s = 200.0
//   cross_check_sigmas = 4.0     # moiré vs lights-only PnP, per axis, combined σ
//   sigma_centroid_px = 0.15     # prior 1σ of a light centroid (pooled with the residual)
//   ...
//
// Value type; reentrant.
#include "config/toml_reader.h"
#include "vision/moire/light_detector.h"
#include "vision/moire/light_identify.h"
#include "vision/moire/refraction.h"
#include "vision/moire/window_phase.h"
#include "vision/moire/window_sampler.h"
#include "vision/motion_bounds.h"

namespace deckhand::moire {

enum class MoireMode : std::uint8_t { kMoire, kLightsOnly };

// The 1σ model (vision/moire/pose_covariance.h; calibrated in docs/moire.md, "Honest σ").
struct SigmaModel {
  double centroid_px = 0.15;       // prior 1σ of a light centroid, pixels
  double centroid_prior_dof = 2;   // … worth this many residual degrees of freedom
  double phase_correlation = 1.5;  // white-noise phase σ × this: neighbouring samples correlate
  double phase_floor_rad = 0.004;  // added in quadrature: harmonic leak, what the fit can't see
  // … for a coarse window standing in for a fine one: 0.6–2 fringes in the window, where the
  // triangle wave's leak into the least-squares phase reaches 0.02 rad (docs/moire.md).
  double coarse_phase_floor_rad = 0.02;
  // The lights-only PnP's σ × this: its errors are hotspot biases more than noise, with heavier
  // tails than the residual shows (a 4σ cross-check must not fire on them).
  double pnp_scale = 1.5;
  double pnp_centroid_px = 0.45;  // … and its own, firmer centroid prior
  double pnp_centroid_prior_dof = 8;
  // 1σ of a light's centroid bias on the board (a hotspot off the disc's centre; issue 4's
  // lights move it up to 2 mm): added, as bias/distance, to the lights' σ where the IMU's tilt
  // stands beside them (the tilt gate and the cross-check's reference), since a bias does not
  // show in the residual.
  double pnp_hotspot_m = 0.001;
  // Per-axis factors on the final σ (x, y, z, roll, pitch, yaw), from the calibration sweep.
  // Calibration seed 7 (moire_accuracy --sigma --frames 50 --seed 7): each factor puts that
  // axis' worst band near a median |e|/σ of 0.5 and its 99.9th percentile inside 5σ; checked on
  // held-out seeds by test_moire_integrity (SigmaIsCalibratedPerAxisAndBand).
  std::array<double, 6> scale{{1.15, 1.15, 1.5, 1.05, 1.05, 1.5}};
};

struct MoireSettings {
  MoireMode mode = MoireMode::kMoire;
  SampleChannel channel = SampleChannel::kBandSum;  // RGB24 only; measured in docs/moire.md
  bool linearize_gamma = true;
  RefractionModel refraction = RefractionModel::kExact;
  PlanSettings plan;
  WindowPhaseSettings phase;
  LightDetectorSettings lights;
  IdentifySettings identify;
  bool tracking = true;
  double roi_margin_px = 24.0;         // added around last frame's lights
  double roi_margin_frac = 0.35;       // … plus this fraction of their extent
  int history_frames = 3;              // frames of loss after which tracking state is dropped
  double max_light_residual_px = 4.0;  // PnP RMS beyond this: mis-identified, frame lost
  MotionBounds motion;                 // validity of every piece of history (issue 18)
  double cross_check_sigmas = 4.0;     // moiré vs lights-only PnP beyond this: resolve or lose
  // The IMU's own roll/pitch (set_attitude_hint) as a second tilt prior for the coarse wraps:
  // its 1σ against the board — the unit's attitude solution in flight plus the board's tilt
  // from level (0: not used). The hint's age adds motion.max_angular_rate × age; beyond
  // imu_hint_max_age_s, or 3σ from the lights' own tilt, it is not used.
  double imu_tilt_sigma_rad = deg_to_rad(2.0);
  double imu_hint_max_age_s = 0.02;
  SigmaModel sigma;
};

// Reads the [moire] table (unknown keys are errors, naming the file and line).
MoireSettings read_moire_settings(TableReader& table);
const char* to_string(MoireMode m) noexcept;

}  // namespace deckhand::moire
