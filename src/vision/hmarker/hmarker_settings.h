#pragma once
// Estimator settings: the [hmarker] table of the daemon config (`deckhand replay --config`).
// Every key is optional; the defaults are the measured best choices (docs/hmarker.md).
//
//   [hmarker]
//   mode = "lines"                 # lines | corners (the corners-only baseline)
//   tracking = true                # search the previous frame's region first
//   attitude_gate = "always"       # always | affine (Lin et al. eq. 9: near-level → 4-DoF)
//   affine_scale_threshold = 0.005 # Δ1 on |W/H − 1| (≈ 1 − cos of the tilt: 5.7°)
//   affine_shear_threshold = 0.005 # Δ2 on |A| and |B|
//   min_altitude_m = 0.4           # distances outside are rejected
//   max_altitude_m = 50.0
//   min_aspect = 0.8               # along/across scale of the H (tilt); oblique views: wider
//   max_aspect = 1.25
//   use_ring = true                # ring edge points in the joint refinement
//   full_frame_fallback = true     # identify among all segments when no cascade ROI verifies
//   small_marker = true            # nothing at frame scale: H-shaped blobs searched upsampled
//                                  # (small_marker.h: distant or small H, 10–40 px)
//   small_marker_candidates = 16   # ... blobs per frame, largest first
//   small_marker_track_below_px = 40  # tracking an H shorter than this: its patch first
//   gradient_threshold = 36        # EDLines edge threshold (Sobel |gx|+|gy|, DN)
//   min_inlier_share = 0.55        # verification: H edge samples found within 1 px
//   min_total_share = 0.45         # ... H and ring samples together
//   min_edges = 6                  # ... H edges supported
//   max_sigma_px = 0.4             # ... RMS of the inlier residuals
//   min_contrast_dn = 12           # ... paint minus deck
//   contour_candidates = true      # scale-free candidates: H-shaped regions (h_contour.h)
//   fit_proportions = true         # the file's proportions as a prior, fitted (h_shape_fit.h)
//   proportion_prior = 0.08        # ... 1σ of that prior, share of the file's value
//   measure_ring = true            # the ring's radii measured; not seen → dropped, never fatal
//   size_tolerance_share = 0.004   # inlier distance and residual limit grow with the H's size
//   yaw_continuity_s = 1.0         # continuity resolves the half turn within this gap
//   deck_yaw_deg = 12.5            # (optional) deck heading in the IMU's yaw frame: absolute yaw
//   ring_cue = true                # H lost while tracking: pose from the ring's ellipse
//   (ring_cue.h) ring_cue_max_age_s = 1.0       # ... only this soon after the last verified H fix
//   ring_cue_yaw_drift_deg_s = 20  # 1σ growth rate of the held yaw's uncertainty
//   ring_min_coverage = 0.35       # share of the ring's perimeter (5° bins) with edge support
//   ring_min_span_deg = 180        # angle the supported bins must span
//   ring_max_rms_px = 0.5          # RMS of the edge points' distances to the circles
//   ring_min_gradient = 10         # edge search: directional derivative, DN/px
//   ring_search_fraction = 0.25    # edge search: ± share of the predicted radius (6–40 px)
//   cascade_file = "cam-pelican_h1.cascade.toml"  # (optional) [cascade] constants,
//                                  # relative to this file (`deckhand hmarker calibrate`)
//   [hmarker.cascade]              # (optional) the same constants inline
//   # Integrity (issue 18, hmarker_integrity.h): history is a prior with a stated validity.
//   max_speed_m_s = 3.0            # vehicle speed relative to the deck, worst case
//   max_angular_rate_deg_s = 200   # body rate, worst case (motion_bounds.h)
//   cross_check = true             # H pose against its vertex-only PnP, combined 4σ
//   cross_check_sigmas = 4.0
//   # σ model (calibrated on renders, docs/hmarker-integrity.md; change only to recalibrate)
//   sigma_scale = 1.0              # multiplies the H pose's σ
//   sigma_edge_correlation = 0.0   # correlation of two edge samples of one H edge
//   sigma_floor_px = 0.05          # edge residual scale, at least
//   max_sigma_lateral_m = 0.01     # an H fix with a larger own lateral σ is lost (weak)
//   max_sigma_tilt_deg = 0.5       # ... or roll/pitch σ
//   sigma_gate_lengths = 6.67      # both limits hold to this range r0 in H lengths (2 m for
//                                  # H-1) and grow beyond it as a fix's σ does: tilt ×
//                                  # (r/r0)^1.5, lateral × (r/r0)^2.5
//   vertex_sigma_scale = 1.5       # multiplies the vertex-only PnP's σ (the cross-check)
//
// Value type; reentrant.
#include <optional>
#include <string>

#include "config/toml_reader.h"
#include "vision/hmarker/hmarker_detector.h"
#include "vision/hmarker/ring_cue.h"
#include "vision/motion_bounds.h"

namespace deckhand::hmarker {

enum class HMarkerMode : std::uint8_t { kLines, kCorners };
enum class AttitudeGate : std::uint8_t { kAlways, kAffine };

struct HMarkerSettings {
  HMarkerMode mode = HMarkerMode::kLines;
  AttitudeGate attitude_gate = AttitudeGate::kAlways;
  double affine_scale_threshold = 0.005;  // 1 − cos(θ): about 5.7° of relative tilt
  double affine_shear_threshold = 0.005;
  double yaw_continuity_s = 1.0;
  std::optional<double> deck_yaw_rad;
  DetectorParams detector;
  CornerBaselineParams corners;
  // Ring cue (never at acquisition: it needs a verified H fix this recent as its prior; targets
  // without a ring never use it).
  bool ring_cue = true;
  double ring_cue_max_age_s = 1.0;
  double ring_cue_yaw_drift_rad_s = deg_to_rad(20.0);
  RingCueParams ring;
  // Integrity (issue 18): the validity of the history, the in-frame cross-check, the σ model.
  MotionBounds motion;
  bool cross_check = true;
  double cross_check_sigmas = 4.0;
  double sigma_scale = 1.0;
  double sigma_edge_correlation = 0.0;
  double sigma_floor_px = 0.05;
  double vertex_sigma_scale = 1.5;
  double max_sigma_lateral_m = 0.01;
  double max_sigma_tilt_rad = deg_to_rad(0.5);
  double sigma_gate_lengths = 2.0 / 0.30;
};

// Reads the [hmarker] table (unknown keys are errors, naming the file, line and key).
HMarkerSettings read_hmarker_settings(TableReader& table);
// The [cascade] constants (also [hmarker.cascade]).
CascadeParams read_cascade_params(TableReader& table);
// The text of a cascade file that read_cascade_params reads back identically.
// Loads the [cascade] table of a cascade file.
CascadeParams load_cascade_file(const std::string& path);
std::string cascade_params_text(const CascadeParams& p, const std::string& comment);
const char* to_string(HMarkerMode m) noexcept;

}  // namespace deckhand::hmarker
