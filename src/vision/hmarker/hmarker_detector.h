#pragma once
// The H-marker detector: one GREY frame in, the marker's pose in the camera frame out.
//
//   threshold (two-peak) → EDLines → ideal segments → feature points → DBSCAN + cascade
//   (layers 1–3, per altitude) → identification (layer 4, vertex map, reconstruction) → planar
//   PnP on the 12 refined vertices (both IPPE branches) → joint edge refinement (H + ring) →
//   verification.
//
// With a prior (the previous frame's pose) the search starts in the predicted ROI and goes
// straight to the model fit (tracking); the full-frame search runs only when that fails.
// Before the segment search, the scale-free contour stage (h_contour.h) proposes regions shaped
// like an H at any size; the cascade only orders the segment search and never gates it.
// Every candidate's proportions are fitted (h_shape_fit.h) — the target file is a prior, not a
// law — and the ring is measured; a described ring that is not seen is dropped
// (Detection::ring_dropped), it never makes a detection fail.
//
// Thread model: thread-bound (owns every work buffer, sized at construction); detect()
// allocates nothing.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/cascade.h"
#include "vision/hmarker/corner_baseline.h"
#include "vision/hmarker/edge_refine.h"
#include "vision/hmarker/edlines.h"
#include "vision/hmarker/h_contour.h"
#include "vision/hmarker/h_identify.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/h_shape_fit.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/planar_pnp.h"
#include "vision/hmarker/small_marker.h"

namespace deckhand::hmarker {

struct VerifyParams {
  double min_inlier_share = 0.55;  // H edge samples within 1 px, of those in view
  double min_total_share = 0.45;   // the same over H and ring samples together
  int min_edges = 6;               // H edges with ≥ 3 inliers
  double max_sigma_px = 0.4;
  double min_contrast_dn = 12;  // paint minus deck, sampled inside and around the H
  // A large H's straight edges bow by pixels under an uncalibrated lens (a nominal pinhole):
  // the inlier distance and the residual limit grow with the H's size, as a share of it.
  double size_tolerance_share = 0.004;
};

struct DetectorParams {
  TwoPeakParams threshold;
  EdLinesParams edlines;
  CascadeParams cascade;
  IdentifyParams identify;
  EdgeRefineParams refine;
  VerifyParams verify;
  bool tracking = true;
  double roi_margin = 0.35;  // tracking ROI: predicted marker box grown by this share
  // Distances outside are rejected. The far limit is wide: a 10-px H of a 0.34 m mat under a
  // nominal 1000 px focal length is 34 m away; pixel sizes bound the search instead.
  double min_altitude_m = 0.4, max_altitude_m = 50.0;
  int max_candidates = 6;  // cascade ROIs examined per frame
  // The two IPPE branches tie (continuity, then gravity decide) when their inlier counts
  // differ by at most this share. A small H has few samples, and its branches differ by noise.
  double branch_tie_share = 0.02;
  // When no cascade ROI yields a verified H, identify among all segments of the frame (the
  // cascade is a fast pre-filter, not a gate; verification keeps false detections out).
  bool full_frame_fallback = true;
  // When nothing verified at frame scale: H-shaped blobs searched upsampled (small_marker.h).
  SmallMarkerParams small;
  // Scale-free candidates (h_contour.h), the fitted proportions and the measured ring
  // (h_shape_fit.h; issue 19).
  ContourParams contour;
  ShapeFitParams shape;
  bool ring_fit = true;
};

enum class DetectPath : std::uint8_t { kNone, kTracking, kCascade, kFullFrame, kSmall, kContour };
const char* to_string(DetectPath p) noexcept;

// Why the last examined candidate was rejected (diagnostics; CSV column `reject`).
enum class Reject : std::uint8_t {
  kNone,
  kNoCandidate,  // nothing reached identification / no H pattern among the segments
  kPnp,          // the vertices gave no pose
  kAltitude,     // pose outside the altitude limits
  kRefine,       // edge refinement failed (too few edge points)
  kInliers,      // too small a share of the outline found on the image edges
  kEdges,        // too few of the 12 edges supported
  kSigma,        // edge residuals too large
  kContrast,     // paint not brighter (darker) than the deck
};
const char* to_string(Reject r) noexcept;

struct Detection {
  bool found = false;
  DetectPath path = DetectPath::kNone;
  PlanarPose pose;         // C ← T after edge refinement
  PlanarPose vertex_pose;  // from the 12 vertices only (PnP)
  PlanarPose alternative;  // the other IPPE branch, refined
  PnpChoice choice = PnpChoice::kReprojection;
  std::array<Vec2, 12> vertices_px{};  // distorted pixels (vertex map order)
  std::array<Vec2, 12> vertices_n{};   // undistorted normalised
  HCandidate candidate;
  RefineResult refine;
  ThresholdResult threshold;
  double contrast_dn = 0;
  Reject reject = Reject::kNone;
  // Affine test of Lin et al. eq. 9 on the vertices: scalings W, H and shears A, B after
  // aligning the major axis, normalised by the overall scale.
  double affine_w = 1, affine_h = 1, affine_a = 0, affine_b = 0;
  std::uint32_t segments = 0, clusters = 0, roi_candidates = 0, identified = 0;
  std::array<std::uint32_t, 4> cascade_passed{};
  std::array<std::int64_t, 6> stage_ns{};  // threshold, segments, cascade, identify, pnp, refine
  double zoom = 1;  // upsampling of the patch the H was found in (small-marker search), else 1
  // The proportions the pose was measured with (the file's, or fitted: h_shape_fit.h) and their
  // error against the file: width, stroke, crossbar, ring outer radius, ring width (fitted /
  // file − 1; 0 where the file's value was kept, NaN where not measured).
  double width_m = 0, stroke_m = 0, crossbar_m = 0, ring_outer_m = 0, ring_width_m = 0;
  std::array<double, 5> proportion_error{};
  bool shape_fitted = false;
  bool ring_dropped = false;  // the file describes a ring; it did not fit this image
  std::uint32_t contour_candidates = 0;
};

struct DetectPrior {
  PlanarPose pose;  // C ← T of the previous frame
  bool valid = false;
  std::optional<Vec3> expected_z_T_in_C;  // gravity aid for the IPPE choice
  // What the prior may decide (issue 18: history is a prior with a stated validity; the
  // estimator sets these from the motion bounds and the time since the prior). The defaults
  // keep the prior's every use.
  bool fit_from_prior = true;      // the direct fit from the prior's homography (else: identify)
  double roi_extra_margin_px = 0;  // the tracking ROI grown by the motion possible since then
  // Bound on the rotation since the prior: continuity decides an IPPE tie only when the two
  // branches are further apart than twice this (0: no bound).
  double max_rotation_rad = 0;
  bool acquire_with_prior = true;  // false: the full search after tracking is a first frame's
  // The frame-scale tracking ROI (false when grown by the motion it would be most of the frame:
  // only a small H's patch around its predicted box is searched with the prior).
  bool track_region = true;
};

class HMarkerDetector {
 public:
  HMarkerDetector(const CameraModel& camera, const HModel& model, const DetectorParams& params);

  const Detection& detect(const ImageView& grey, const DetectPrior& prior);
  const Detection& last() const noexcept { return result_; }

  const DetectorParams& params() const noexcept { return params_; }
  // The small-marker search tries its patch by lines first, then with the contour stage.
  void set_contour_enabled(bool on) noexcept { params_.contour.enabled = on; }
  const HModel& model() const noexcept { return model_; }
  const CameraModel& camera() const noexcept { return camera_; }
  // Exposed for the calibration command and tests.
  const BoundedVector<IdealSegment>& ideal_segments() const noexcept { return ideal_; }
  const BoundedVector<FeaturePoint>& feature_points() const noexcept { return features_; }
  Cascade& cascade() noexcept { return cascade_; }
  EdLinesDetector& edlines() noexcept { return edlines_; }
  // The small-marker search's figures of the last frame (null when it is disabled).
  const SmallMarkerStats* small_marker_stats() const noexcept {
    return small_ ? &small_->stats() : nullptr;
  }
  const SmallMarkerSearch& small_marker() const noexcept { return *small_; }
  const ContourCandidates& contour() const noexcept { return contour_; }
  // For a patch detector (small_marker.h): the pixel grid, edge thresholds and residual limit
  // of the next detect(); `width` × `height` at most the constructed size.
  void set_pixel_grid(const Intrinsics& k, int width, int height, int gradient_threshold,
                      int anchor_threshold, double max_sigma_px) noexcept;

 private:
  void find_segments(const ImageView& grey, PixelRect roi);
  bool try_candidate(const ImageView& grey, const HCandidate& cand, const DetectPrior& prior,
                     Detection& out);
  bool try_contour(const ImageView& grey, const ThresholdResult& t, const DetectPrior& prior,
                   Detection& r);
  bool verify(const ImageView& grey, const PnpResult& pnp, const DetectPrior& prior,
              Detection& out);
  void use_model(const HModel& m);
  bool finish(const ImageView& grey, const PnpResult& pnp, const DetectPrior& prior,
              Detection& out);
  double contrast(const ImageView& grey, const PlanarPose& pose) const;
  // ≥ 1 when a dense grid of paint and deck points agrees with the H (see the .cpp).
  double paint_consistency(const ImageView& grey, const PlanarPose& pose) const;
  PixelRect predicted_roi(const PlanarPose& pose, double extra_margin_px = 0) const;
  PixelRect predicted_h_box(const PlanarPose& pose) const;  // the H's outline only
  void affine_test(Detection& d) const;

  CameraModel camera_;
  HModel model_;  // the target file's
  HModel work_;   // the current candidate's: fitted proportions, measured or dropped ring
  bool work_fitted_ = false;  // work_'s H proportions are fitted, not the file's
  double base_fx_ = 1;        // the frame camera's (a patch detector's camera_ is zoomed)
  DetectorParams params_;
  EdLinesDetector edlines_;
  Cascade cascade_;
  HIdentifier identifier_;
  EdgeRefiner refiner_;
  BoundedVector<LineSegment> segments_;
  BoundedVector<IdealSegment> ideal_;
  BoundedVector<IdealSegment> roi_segments_;
  BoundedVector<FeaturePoint> features_;
  BoundedVector<ClusterCandidate> clusters_;
  BoundedVector<HCandidate> candidates_;
  ContourCandidates contour_;
  BoundedVector<HCandidate> contour_candidates_;
  std::unique_ptr<SmallMarkerSearch> small_;
  Detection result_;
};

}  // namespace deckhand::hmarker
