#pragma once
// Feature-point clustering and the coarse-to-fine cascade of Lin et al. §3.3–3.4.
//
// Every segment maps to a feature point: its mid-point, slope (eq. 1) and length (eq. 2).
// DBSCAN groups the points with minPts = 7 and an eps that follows the altitude (eq. 3). Then:
//   layer 1  the cluster's point count lies in points(h) ± δ1 (eq. 4);
//   layer 2  a square ROI of side roi(h) (eq. 5) centred on the cluster holds a share of
//            marker-class pixels within white_ratio ± δ2 (eq. 6);
//   layer 3  at least in_roi_share of the cluster's segments lie (partly) inside the ROI;
//   layer 4  connectivity/perpendicularity chains — done by the identifier on the ROI's
//            segments (h_identify.h), which also numbers the vertices.
// The curves are a/(h + b) + c, the form of eqs. 3–5. The defaults are Lin et al.'s fits; other
// constants come from the estimator's config ([hmarker.cascade] or cascade_file), e.g. a file
// that `deckhand hmarker calibrate` measured on renders for a camera and target
// (cascade_calibration.h; docs/hmarker.md, "Calibration").
// Without an altitude estimate the cascade runs for each altitude hypothesis of the operating
// envelope.
//
// Thread model: thread-bound (owns the DBSCAN buffers); run() allocates nothing.
#include <array>
#include <cstdint>
#include <span>

#include "core/image.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/h_identify.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

struct CascadeCurve {
  double a = 0, b = 0, c = 0;
  double operator()(double h) const noexcept { return a / (h + b) + c; }
};

struct CascadeParams {
  int min_pts = 7;
  // Lin et al.'s fits for their camera (the same sensor and lens as cam-pelican) as defaults;
  // configured values replace them.
  CascadeCurve eps_px{71.8, -0.4291, 22.0};       // eq. 3
  CascadeCurve points{290.0, 3.117, 0.0};         // eq. 4
  double points_delta = 20;                       // δ1
  CascadeCurve roi_px{606.9, 0.2071, 0.0};        // eq. 5
  double white_ratio = 0.30, white_delta = 0.10;  // eq. 6, δ2
  double in_roi_share = 0.70;                     // layer 3
  int min_junctions = 2;                          // layer 4
  bool local_threshold = true;  // layer 2 uses the ROI's own two-peak threshold (see docs)
  std::array<double, 6> altitude_hypotheses_m{1.0, 1.3, 1.6, 2.0, 2.4, 2.8};
  int n_hypotheses = 6;
};

struct FeaturePoint {
  Vec2 mid = Vec2::Zero();  // ideal pixels
  double slope = 0;         // eq. 1 (dy/dx; ±1e9 for vertical)
  double length = 0;        // eq. 2
};

struct ClusterCandidate {
  Vec2 centre = Vec2::Zero();
  int points = 0;
  double altitude_m = 0;  // hypothesis it passed for
  PixelRect roi;          // ideal-pixel square, not clipped
  double white_ratio = 0;
  double in_roi_share = 0;
  int layer = 0;  // last layer passed (3 = ready for layer 4)
};

struct CascadeStats {
  std::uint32_t clusters = 0;
  std::array<std::uint32_t, 4> passed{};  // layers 1..3 (index 1..3)
};

class Cascade {
 public:
  static constexpr std::size_t kMaxPoints = 4096;

  Cascade(int width, int height, const CascadeParams& params = {});

  // Candidate ROIs among the feature points for one altitude (or every hypothesis when
  // altitude_m <= 0), deduplicated. `grey` and `polarity` serve the white-ratio layer.
  std::size_t run(std::span<const FeaturePoint> pts, const ImageView& grey,
                  const ThresholdResult& global, MarkerPolarity polarity, double altitude_m,
                  BoundedVector<ClusterCandidate>& out);

  const CascadeParams& params() const noexcept { return params_; }
  CascadeParams& mutable_params() noexcept { return params_; }
  const CascadeStats& stats() const noexcept { return stats_; }

  // DBSCAN labels of the last clustering (−1 noise); exposed for calibration and tests.
  std::size_t dbscan(std::span<const FeaturePoint> pts, double eps);
  std::span<const std::int32_t> labels() const noexcept { return {labels_.data(), n_points_}; }

 private:
  void run_one(std::span<const FeaturePoint> pts, const ImageView& grey,
               const ThresholdResult& global, MarkerPolarity polarity, double h,
               BoundedVector<ClusterCandidate>& out);

  int width_, height_;
  CascadeParams params_;
  std::array<std::int32_t, kMaxPoints> labels_{};
  std::array<std::int32_t, kMaxPoints> next_{};
  std::array<std::int32_t, kMaxPoints> queue_{};
  BoundedVector<std::int32_t> cell_head_;
  std::size_t n_points_ = 0;
  CascadeStats stats_;
};

FeaturePoint feature_point(const IdealSegment& s) noexcept;

}  // namespace deckhand::hmarker
