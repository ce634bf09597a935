#pragma once
// The corners-only baseline, kept in the product for comparison (issue 5): two-peak threshold,
// connected components of the marker class, outer contour of each, Douglas–Peucker polygon; a
// 12-gon whose convex/concave corner pattern is the H's (C C C V V C C C C V V C) is numbered by
// the vertex map, its corners are sharpened by intersecting lines fitted to the contour between
// them, undistorted, and handed to the planar PnP. No segment detector, no edge refinement, no
// tracking: what it finds is what a plain "threshold + contour + solvePnP" pipeline finds.
//
// Thread model: thread-bound (owns label planes and contour buffers); detect() allocates
// nothing.
#include <array>
#include <cstdint>

#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/image_buffers.h"
#include "vision/hmarker/planar_pnp.h"

namespace deckhand::hmarker {

struct CornerBaselineParams {
  int min_area_px = 60;
  int max_area_px = 120000;
  double dp_epsilon_share = 0.015;  // Douglas–Peucker tolerance, share of the contour length
  TwoPeakParams threshold;
};

struct CornerBaselineResult {
  bool found = false;
  std::array<Vec2, 12> vertices_px{};  // distorted pixels, model vertex order
  std::array<Vec2, 12> vertices_n{};   // undistorted normalised
  PnpResult pnp;
  ThresholdResult threshold;
  int components = 0, twelve_gons = 0;
};

struct Blob {
  std::int32_t label = 0;
  std::int32_t area = 0;
  PixelRect box;  // bounding box
};

class CornerBaseline {
 public:
  CornerBaseline(const CameraModel& camera, const HModel& model,
                 const CornerBaselineParams& params = {});
  const CornerBaselineResult& detect(const ImageView& grey, const PnpPriors& priors = {});

  // Connected components (4-connected) of the marker class under `t`, largest first, at most
  // `out.capacity()`; the detector's small-marker pass uses them too.
  std::size_t blobs(const ImageView& grey, const ThresholdResult& t, BoundedVector<Blob>& out);

 private:
  void label(const ImageView& grey, const ThresholdResult& t);
  bool trace(int label, int sx, int sy);
  bool polygon(std::array<Vec2, 12>& corners);

  CameraModel camera_;
  HModel model_;
  CornerBaselineParams params_;
  Plane<std::int32_t> labels_;
  BoundedVector<std::int32_t> parent_;
  BoundedVector<std::int32_t> area_;
  BoundedVector<std::int32_t> first_;  // raster-first pixel index of each root label
  BoundedVector<PixelRect> box_;
  BoundedVector<Vec2> contour_;
  BoundedVector<std::int32_t> keep_;
  CornerBaselineResult result_;
};

}  // namespace deckhand::hmarker
