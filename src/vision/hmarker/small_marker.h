#pragma once
// The small-marker search: an H seen from far away or printed small spans 10–40 px with strokes
// of 2–4 px. EDLines' 5×5 smoothing merges the two sides of such a stroke and its a-contrario
// test, counted over the whole frame, finds 10-px edges meaningless, so the frame-level search
// sees nothing. Here, blobs of the paint's class shaped like an H are cut out with a margin,
// upsampled k×
// bilinearly so that the H spans about `target_px`, and searched by a detector of their own.
// The patch's pixels are the frame's scaled by k and shifted, so the patch camera is the same
// lens with K' = S·K — the distortion acts on normalised coordinates and is unchanged — and the
// pose found in the patch is the pose in the frame camera, with no mapping back but the vertex
// pixels. Gradients per patch pixel are k× weaker, so the patch detector's edge thresholds are
// divided by k and its residual limit (patch pixels) multiplied by k.
//
// The blobs are the components (corner_baseline.h) of an adaptive mask — paint when a pixel is
// `adaptive_offset_dn` beyond the mean of the (2r+1)² window around it — not of the frame's
// two-peak threshold: a small H is a few hundred pixels of a frame whose histogram the floor,
// the paper and glare decide, and the global threshold often puts it on the deck's side. Kept
// are blobs whose bounding box has the size and fill of an H seen at any yaw.
//
// Thread model: thread-bound (owns the label planes, the patch and the patch detector, all
// sized at construction); search() allocates nothing.
#include <cstdint>
#include <memory>

#include "geometry/camera_model.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/corner_baseline.h"
#include "vision/hmarker/h_contour.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/histogram_threshold.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

struct DetectorParams;
struct Detection;
struct DetectPrior;
class HMarkerDetector;

struct SmallMarkerParams {
  bool enabled = true;
  int min_box_px = 8;  // the blob's bounding box, longer side
  int max_box_px = 160;
  // Blob area / bounding-box area, relative to the H's own range over yaw (model: its paint
  // area over its bounding box turned 0…90°): blur, thresholding and perspective widen it.
  double fill_low = 0.75;
  double fill_high = 1.6;
  double target_px = 96;  // the H's longer side after upsampling
  double max_zoom = 4;
  double margin_share = 0.6;  // context around the blob, share of its longer side
  int max_candidates = 16;
  // While tracking, an H predicted shorter than this (longer box side, frame pixels) is searched
  // in its patch first; longer ones are found better at frame scale.
  int track_below_px = 40;  // blobs searched per frame, largest first
  int patch_px = 320;       // side of the patch buffer (and of the patch camera)
  // The H found must be the blob searched: its outline's bounding box (frame pixels) overlaps
  // the blob's by at least this intersection-over-union. A patch holds more than its blob (the
  // stars of a helipad, a fragment of clutter), and a small H fitted to those verifies at patch
  // scale as easily as the real one.
  double min_box_iou = 0.5;
  int adaptive_radius_px = 20;
  int adaptive_offset_dn = 12;
};

struct SmallMarkerStats {
  std::uint32_t blobs = 0;     // components of the paint class in the frame
  std::uint32_t searched = 0;  // H-shaped ones searched in a patch
  double zoom = 0;             // k of the patch that gave the detection
};

class SmallMarkerSearch {
 public:
  SmallMarkerSearch(const CameraModel& camera, const HModel& model, const DetectorParams& params);
  ~SmallMarkerSearch();
  SmallMarkerSearch(const SmallMarkerSearch&) = delete;
  SmallMarkerSearch& operator=(const SmallMarkerSearch&) = delete;

  // Searches the H-shaped blobs of `grey`; on success fills `out` (a
  // verified detection in the frame camera, vertex pixels in the frame) and returns true.
  // `out` keeps the last rejection otherwise.
  bool search(const ImageView& grey, const DetectPrior& prior, Detection& out);
  // One region of the frame (e.g. the tracked marker's predicted box, in frame pixels); the H
  // found must overlap `box` by `min_iou`.
  bool search_region(const ImageView& grey, const PixelRect& box, const DetectPrior& prior,
                     Detection& out, double min_iou);

  const SmallMarkerStats& stats() const noexcept { return stats_; }
  // The last patch searched and its detector (tests, hmarker_devtool).
  ImageView last_patch() const noexcept;
  const HMarkerDetector& patch_detector() const noexcept { return *detector_; }

 private:
  bool plausible(const Blob& b) const noexcept;
  void adaptive_mask(const ImageView& grey);

  CameraModel camera_;
  HModel model_;
  SmallMarkerParams params_;
  int base_gradient_, base_anchor_;
  double base_sigma_px_;
  bool contour_in_patch_;  // the frame's contour stage: the patch's second try
  MarkerPolarity polarity_;
  double fill_min_ = 0, fill_max_ = 1;        // the H's own fill range over yaw
  double side_min_px_ = 0, side_max_px_ = 0;  // its box over the altitude envelope
  Plane<std::uint32_t> integral_;             // (W+1) × (H+1) summed-area table
  Plane<std::uint8_t> mask_;                  // 255 where paint
  ContourCandidates components_;              // labels mask_ by runs (light-on-dark: paint = 255)
  BoundedVector<Blob> blobs_;
  Plane<std::uint8_t> patch_;
  int patch_w_ = 0, patch_h_ = 0;
  std::unique_ptr<HMarkerDetector> detector_;
  SmallMarkerStats stats_;
};

}  // namespace deckhand::hmarker
