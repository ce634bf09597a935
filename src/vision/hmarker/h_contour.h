#pragma once
// The scale-free candidate stage (issue 19): regions of the paint class whose outer contour has
// the topology and turning pattern of the H's 12 corners, at any size from ~14 px to the frame's
// height, any yaw, under perspective, either polarity. Beside EDLines + DBSCAN + cascade, whose
// bands follow an altitude prior: nothing here depends on the altitude or on the cascade.
//
//  1. one threshold of the frame (the two-peak threshold: any level between the deck's and the
//     paint's separates an H from the deck around it, so the exact value matters little), and
//     8-connected components labelled by runs (union–find over row runs: ~1 ms on 1280×800);
//  2. components whose bounding box is at least `min_side_px`, not touching the frame's border
//     (the whole H in view), with the area/box fill of an H at some yaw, largest first;
//  3. the outer border traced on the threshold itself (Moore neighbours, no label plane), in
//     ideal pixels; a Douglas–Peucker polygon with a small tolerance, then reduced to 12 corners
//     by dropping the least significant vertex at a time (what remains after folds, worn paint
//     and JPEG blocks add small steps); kept when the turning pattern is the H's
//     (C C C V V C C C C V V C, convex C, concave V) and every contour pixel lies near the 12-gon;
//  4. each corner sharpened: lines fitted to the contour runs on either side, intersected, moved
//     out half a pixel (the traced pixels are inside the threshold crossing).
//
// A candidate carries the 12 corners in model order (one of the two half-turn labellings) and
// the plane → image homography of the model fitted to them; the detector's PnP, shape fit,
// joint edge refinement and verification decide. Proportions need not match the model: the
// corner pattern is topological, and the fit tolerance is a share of the H's size.
//
// Thread model: thread-bound (owns its run and contour buffers, sized at construction); find()
// allocates nothing.
#include <cstdint>

#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/corner_baseline.h"
#include "vision/hmarker/h_identify.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

struct ContourParams {
  bool enabled = true;
  int min_side_px = 14;  // component bounding box, longer side
  // Area / bounding-box area relative to the H's own range over yaw (blur, perspective, worn
  // paint and folds widen it).
  double fill_low = 0.6, fill_high = 1.5;
  int max_components = 12;  // traced per threshold, largest first
  // Every traced border pixel lies within this share of the H's size (plus 1.5 px) of the 12-gon.
  double max_deviation_share = 0.03;
};

struct ContourStats {
  std::uint32_t components = 0, plausible = 0, traced = 0, twelve_gons = 0;
};

class ContourCandidates {
 public:
  ContourCandidates(const CameraModel& camera, const HModel& model, const ContourParams& params);

  // Candidates among the paint-class regions of `grey` under `t` (at most out.capacity()).
  std::size_t find(const ImageView& grey, const ThresholdResult& t, BoundedVector<HCandidate>& out);
  // The 8-connected regions of the paint class alone (area, box), largest first, at most
  // out.capacity(): the small-marker search's blobs, labelled by runs.
  std::size_t blobs(const ImageView& grey, const ThresholdResult& t, BoundedVector<Blob>& out);

  // The pixel grid of the next find() (a resampled patch of the same lens).
  void set_pixel_grid(const Intrinsics& k, int width, int height) noexcept {
    camera_.set_intrinsics(k);
    camera_.set_size(width, height);
  }
  const ContourStats& stats() const noexcept { return stats_; }

 private:
  struct Run {
    std::int32_t x0, x1, y, label;
  };
  struct Component {
    std::int32_t area = 0;
    PixelRect box;
    std::int32_t sx = 0, sy = 0;  // raster-first pixel
  };
  void label_runs(const ImageView& grey, const ThresholdResult& t, int W, int H);
  void collect_components();
  bool trace(const ImageView& grey, const ThresholdResult& t, int sx, int sy, int W, int H);
  bool twelve_corners(std::array<Vec2, 12>& corners, double& size_px);

  CameraModel camera_;
  HModel model_;
  ContourParams params_;
  double fill_min_ = 0, fill_max_ = 1;
  BoundedVector<Run> runs_;
  BoundedVector<std::int32_t> parent_;
  BoundedVector<Component> comps_;
  BoundedVector<std::int32_t> order_;
  BoundedVector<Vec2> contour_;
  BoundedVector<std::int32_t> keep_;
  ContourStats stats_;
};

}  // namespace deckhand::hmarker
