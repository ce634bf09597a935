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
//   max_altitude_m = 6.0
//   min_aspect = 0.8               # along/across scale of the H (tilt); oblique views: wider
//   max_aspect = 1.25
//   use_ring = true                # ring edge points in the joint refinement
//   full_frame_fallback = true     # identify among all segments when no cascade ROI verifies
//   gradient_threshold = 36        # EDLines edge threshold (Sobel |gx|+|gy|, DN)
//   min_inlier_share = 0.55        # verification: H edge samples found within 1 px
//   min_total_share = 0.45         # ... H and ring samples together
//   min_edges = 6                  # ... H edges supported
//   max_sigma_px = 0.4             # ... RMS of the inlier residuals
//   min_contrast_dn = 12           # ... paint minus deck
//   yaw_continuity_s = 1.0         # continuity resolves the half turn within this gap
//   deck_yaw_deg = 12.5            # (optional) deck heading in the IMU's yaw frame: absolute yaw
//   cascade_file = "cam-pelican_h1.cascade.toml"  # (optional) [cascade] constants,
//                                  # relative to this file (no calibration command yet)
//   [hmarker.cascade]              # (optional) the same constants inline
//
// Value type; reentrant.
#include <optional>
#include <string>

#include "config/toml_reader.h"
#include "vision/hmarker/hmarker_detector.h"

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
