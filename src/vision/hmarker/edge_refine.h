#pragma once
// Joint sub-pixel refinement of the pose on the image edges (beyond Lin et al., who refine the
// 12 vertices only): every edge of the H and both edge circles of the ring are sampled along the
// current projection; at each sample a 1-D search along the projected normal finds the maximum
// of the directional image derivative with the paint's polarity (sub-pixel by a parabola through
// the three best samples); the found points are undistorted and the 6-DoF pose is refined by
// iteratively reweighted Gauss–Newton (Huber, then Tukey) on their distances to the model,
// measured on the target plane and scaled to pixels. Occluders and clutter show up as missing
// or outlying samples and lose their weight.
//
// Thread model: thread-bound (owns the sample buffer); refine() allocates nothing.
#include <algorithm>
#include <array>
#include <cstdint>

#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/edlines.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/planar_pnp.h"

namespace deckhand::hmarker {

struct EdgeRefineParams {
  double sample_spacing_px = 2.0;  // along each edge (raised automatically above max_samples)
  double corner_margin_px = 3.0;   // blur rounds corners: stay this far from the vertices
  // Rounds: the H alone within ±search_px; then with the ring within ±ring_search_px (the H's
  // pose is now good enough to find it); then everything within ±2.
  int search_px = 4;
  int ring_search_px = 6;
  int iterations = 6;        // Gauss–Newton steps per round
  double min_gradient = 12;  // |directional derivative| in Sobel DN units
  double huber_px = 1.0;
  double tukey_px = 2.5;
  bool use_ring = true;
  std::size_t max_samples = 2400;
};

enum : int { kFeatureRingOuter = 12, kFeatureRingInner = 13, kFeatureCount = 14 };

struct EdgeSample {
  Vec2 xn = Vec2::Zero();  // undistorted normalised coordinates of the found edge point
  float scale = 1;         // pixels per metre on the plane at this point
  float weight = 1;        // robust weight of the last iteration
  float residual_px = 0;
  std::int16_t feature = 0;  // 0..11 H edges, 12/13 ring outer/inner
};

struct RefineResult {
  PlanarPose pose;
  Mat6 information = Mat6::Zero();  // JᵀWJ in pixels
  double sigma_px = 0;              // robust residual scale of the inliers
  int samples_h = 0, inliers_h = 0;
  int samples_ring = 0, inliers_ring = 0;
  int attempted_h = 0, attempted_ring = 0;  // sample positions tried (in view)
  std::array<std::int16_t, kFeatureCount> inliers_by_feature{};
  std::array<std::int16_t, kFeatureCount> attempted_by_feature{};
  bool ok = false;
  // Edges with inliers on at least half of their samples in view (and at least 3 when they had
  // 6 or more): short edges of a small H count with the few samples they have.
  int edges_supported() const noexcept {
    int n = 0;
    for (int i = 0; i < 12; ++i) {
      const int att = attempted_by_feature[static_cast<std::size_t>(i)];
      const int need = std::max(1, std::min(3, (att + 1) / 2));
      n += att > 0 && inliers_by_feature[static_cast<std::size_t>(i)] >= need;
    }
    return n;
  }
};

class EdgeRefiner {
 public:
  EdgeRefiner(const CameraModel& camera, const HModel& model, const EdgeRefineParams& params = {});

  // `planes` must hold the gradients of the current frame around the marker.
  RefineResult refine(const EdLinesDetector& planes, const PlanarPose& initial);

  const EdgeRefineParams& params() const noexcept { return params_; }
  // The pixel grid of the next refine() (a resampled patch of the same lens).
  void set_pixel_grid(const Intrinsics& k, int width, int height) noexcept {
    camera_.set_intrinsics(k);
    camera_.set_size(width, height);
  }
  const BoundedVector<EdgeSample>& samples() const noexcept { return samples_; }
  // The model of the next refine() (the detector's per-candidate fitted proportions, issue 19).
  void set_model(const HModel& model) noexcept { model_ = model; }
  // An image upsampled k× has k× weaker derivatives per pixel (small_marker.h).
  void set_min_gradient(double g) noexcept { params_.min_gradient = g; }

 private:
  void sample(const EdLinesDetector& planes, const PlanarPose& pose, int search_px, bool with_ring,
              RefineResult& res);
  bool sample_one(const EdLinesDetector& planes, const PlanarPose& pose, const Vec2& X_T,
                  const Vec2& inward_T, int search_px, int feature);
  double iterate(PlanarPose& pose, bool tukey, Mat6* info, double* sigma);

  CameraModel camera_;
  HModel model_;
  EdgeRefineParams params_;
  BoundedVector<EdgeSample> samples_;
  std::array<std::int16_t, kFeatureCount> attempt_counts_{};
};

}  // namespace deckhand::hmarker
