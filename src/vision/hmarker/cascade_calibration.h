#pragma once
// Re-deriving the cascade's constants (cascade.h: eqs. 3–6 and layer 3) from frames whose
// truth is known — what `deckhand hmarker calibrate` runs on renders (docs/hmarker.md,
// "Calibration").
//
// Per frame the detector's own threshold, EDLines and feature-point stages run on the image, and
// the truth (the H's outline projected to ideal pixels) picks the H's feature points. Then, in
// three passes because each quantity depends on the curve fitted before it, exactly as the
// cascade computes it:
//   1. eps: the smallest DBSCAN eps (minPts of the cascade) that keeps the H's points one
//      cluster, on the H's points alone (more points only join clusters, so this is enough);
//   2. with the fitted eps(h): the point count of the cluster holding the H in the whole frame
//      (what layer 1 compares), and the side of the square, centred on that cluster like the
//      cascade's ROI, that holds the whole H outline;
//   3. with the fitted roi(h): the marker-class share in that ROI (the cascade's threshold and
//      sampling) and the share of the cluster's points inside it (layer 3).
// Curves a/(h+b)+c by least squares (fit_cascade_curve); the tolerances from the spread (see
// CalibrationRules). Everything is deterministic: same frames → the same bits.
//
// This part needs no renderer (frames could equally come from annotated photographs); the
// render-driven frame source is calibration/render_calibration.h, a separate library so that
// the vision library does not depend on the renderer.
//
// Free functions on value types; reentrant.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "vision/hmarker/cascade.h"
#include "vision/hmarker/hmarker_detector.h"

namespace deckhand::hmarker {

struct CalibrationFrame {
  double altitude_m = 0;              // truth: depth of the marker's origin along the camera axis
  bool has_marker = true;             // false: a marker-free deck (false candidates only)
  std::array<Vec2, 12> outline_px{};  // the H's 12 vertices, ideal pixels (as feature points)
  int width = 0, height = 0;
  std::vector<std::uint8_t> grey;    // the frame, GREY, width × height
  std::vector<FeaturePoint> points;  // the detector's feature points, in its order
  std::vector<std::uint8_t> on_h;    // per point: 1 when its segment lies on the H's outline
  ThresholdResult threshold;         // the frame's global two-peak threshold
  MarkerPolarity polarity = MarkerPolarity::kLightOnDark;

  ImageView view() const noexcept;
  int h_points() const noexcept;
};

// True when the segment lies along one of the outline's 12 edges: both ends within tol_px of
// the edge and the direction within 12° of it.
bool segment_on_outline(const IdealSegment& s, const std::array<Vec2, 12>& outline_px,
                        double tol_px) noexcept;

// Runs detector.detect() without a prior on `grey` (construct the detector with
// max_candidates = 0 and full_frame_fallback = false: only the stages up to the feature points
// are used) and keeps its global threshold, feature points and the H labels from the truth.
// `outline_px` null: a marker-free frame.
CalibrationFrame capture_calibration_frame(HMarkerDetector& detector, const ImageView& grey,
                                           double altitude_m,
                                           const std::array<Vec2, 12>* outline_px,
                                           double tol_px = 2.5);

struct CurveFit {
  CascadeCurve curve;  // the least-squares curve
  double rms = 0;      // RMS residual of that curve over the samples
  int samples = 0;
};

// Least-squares a/(h + b) + c through (h_i, y_i): for a fixed b the model is linear in (a, c)
// and solved in closed form; b is searched on a grid over [−0.75·min h, 30] (denser near the
// pole) and refined by golden section between the best grid point's neighbours. Deterministic.
// Throws std::invalid_argument with fewer than three distinct altitudes or h ≤ 0.
CurveFit fit_cascade_curve(std::span<const double> h, std::span<const double> y);

// How the tolerances follow from the measured spread: every band is the narrowest that holds
// `coverage` of the calibration samples, then widened by `margin` for frames not seen.
//   eps_px, roi_px  least-squares curve with a and c scaled by margin × the coverage quantile
//                   of measured/fitted (so the curve lies above the need in ≥ coverage);
//   points_delta    δ1 = ceil(margin × coverage quantile of |count − points(h)|);
//   white_ratio     the centre of the central coverage interval, δ2 = margin × its half-width;
//   in_roi_share    1 − margin × (1 − the (1 − coverage) quantile);
//   min_pts         the base's (7) unless the H has fewer feature points in more than
//                   (1 − coverage) of the frames (a small H): then that quantile, at least 2.
struct CalibrationRules {
  double coverage = 0.99;
  double margin = 1.1;
};

struct FrameSample {
  double altitude_m = 0;
  int h_points = 0;         // the H's own feature points
  bool usable = false;      // ≥ min_pts of them (else the H was not found by EDLines)
  double eps_px = 0;        // pass 1
  int cluster_points = 0;   // pass 2: the cluster holding most of the H's points
  double h_in_cluster = 0;  // share of the H's points in that cluster
  double roi_px = 0;        // pass 2: centred square that holds the H
  double white_ratio = 0;   // pass 3
  double in_roi_share = 0;  // pass 3
};

struct CalibrationResult {
  CascadeParams params;       // the calibrated constants (min_pts etc. from the base)
  CurveFit eps, points, roi;  // least-squares fits before scaling (their RMS residuals)
  double eps_scale = 1, roi_scale = 1;
  double white_lo = 0, white_hi = 0;  // central coverage interval of the white ratio
  double in_roi_lo = 0;               // (1 − coverage) quantile of the in-ROI share
  int frames = 0, usable = 0;         // frames with the marker; those with the H found
  std::vector<FrameSample> samples;   // one per marker frame, in frame order
};

// Calibrates on the marker frames of `frames` (marker-free ones are skipped). min_junctions and
// local_threshold come from `base`, min_pts too unless the H is too small for it (above); the
// altitude hypotheses are six, geometrically spaced over the frames' altitude range. Throws
// std::invalid_argument when fewer than three distinct altitudes have a usable frame.
CalibrationResult calibrate_cascade(std::span<const CalibrationFrame> frames,
                                    const CascadeParams& base = {},
                                    const CalibrationRules& rules = {});

// The cascade itself (Cascade::run) with `params` on frames: a marker frame passes when a
// layer-3 candidate's centre lies inside the bounding box of the H's outline; every other
// layer-3 candidate is a false one. Both with the true altitude (a prior) and over the
// altitude hypotheses (a search without one).
struct CascadeCheck {
  int frames = 0;         // with the marker
  int passed = 0;         // the true H through layers 1–3 at the true altitude
  int passed_search = 0;  // ... at some altitude hypothesis
  int marker_free_frames = 0;
  int false_candidates = 0;         // marker-free frames, true altitude
  int false_candidates_search = 0;  // marker-free frames, over the hypotheses
  double pass_rate() const noexcept { return frames ? double(passed) / frames : 0.0; }
  double pass_rate_search() const noexcept { return frames ? double(passed_search) / frames : 0.0; }
};
CascadeCheck check_cascade(const CascadeParams& params, std::span<const CalibrationFrame> frames);

}  // namespace deckhand::hmarker
