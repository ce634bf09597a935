#pragma once
// Line-segment detector of the EDLines class (Akinlar & Topal 2011), written for this project:
//
//  1. 5×5 Gaussian smoothing (σ ≈ 1) and Sobel gradients, |gx| + |gy| as magnitude;
//  2. anchors: pixels whose magnitude peaks across the edge by anchor_threshold;
//  3. Edge Drawing: from the anchors, strongest first, walk along the ridge of the gradient
//     magnitude (three candidate neighbours per step) to get one-pixel-wide edge chains;
//  4. least-squares line fitting along each chain: a segment starts from min_length pixels that
//     fit a line within line_fit_error_px and grows while the chain stays within it;
//  5. a-contrario (Helmholtz) validation: a segment of n samples with k whose raw-image gradient
//     is aligned with its normal within p·π is kept only when NFA = (W·H)² · B(n, k, p) ≤ 1 —
//     the expected number of such segments in pure noise is below one.
//
// The minimum length is the shortest segment that can pass validation at all. The binomial
// tail is tabulated once at construction with only +, ×, ÷ (no libm), so the same segments come
// out on every architecture.
//
// Thread model: an instance is thread-bound (it owns the working planes); detect() allocates
// nothing and keeps the gradient planes of its last call for sub-pixel refinement.
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "geometry/pose.h"
#include "vision/hmarker/bounded_vector.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

struct EdLinesParams {
  int gradient_threshold = 36;      // |gx|+|gy| (Sobel, DN), edge pixels need at least this
  int anchor_threshold = 8;         // an anchor beats both neighbours across the edge by this
  int scan_interval = 1;            // anchors on every n-th row and column
  double line_fit_error_px = 1.0;   // chain pixels within this of the fitted line
  int min_length_px = 0;            // 0: the shortest length that can be meaningful (a-contrario)
  double aligned_fraction = 0.125;  // p: alignment tolerance p·π
  double log10_epsilon = 0.0;       // keep segments with NFA ≤ 10^log10_epsilon
  bool validate = true;
  // A-contrario test count of the fine pass (detect(..., fine = true)): segments searched in a
  // small region around a candidate compete with fewer alternatives, so shorter ones become
  // meaningful. (fine_test_size_px)² pixels → ((fine_test_size_px)²)² tests.
  int fine_test_size_px = 96;
  std::size_t max_segments = 4096;
  std::size_t max_chain_pixels = 200000;
};

struct LineSegment {
  Vec2 p0 = Vec2::Zero();  // ends, pixels (distorted image), on the fitted line
  Vec2 p1 = Vec2::Zero();
  Vec2 normal = Vec2::Zero();  // unit, pointing from the dark side to the light side
  double length_px = 0;
  std::int32_t pixels = 0;   // chain pixels fitted
  std::int32_t aligned = 0;  // aligned validation samples
  std::int32_t chain = 0;    // Edge Drawing chain it came from
  Vec2 mid() const { return 0.5 * (p0 + p1); }
  Vec2 direction() const { return (p1 - p0) / length_px; }
};

struct EdLinesStats {
  std::uint32_t anchors = 0;
  std::uint32_t chains = 0;
  std::uint32_t candidates = 0;  // fitted segments before validation
  std::uint32_t rejected = 0;    // failed validation
  std::uint32_t overflow = 0;    // segments or pixels refused by full buffers
};

class EdLinesDetector {
 public:
  // width × height: the camera's image size (also fixes the number of tests in the NFA).
  EdLinesDetector(int width, int height, const EdLinesParams& params = {});

  // Segments in `roi` of `grey` (GREY, at most width × height). `out` is cleared first. With
  // `fine`, validation counts the tests of a fine_test_size_px square instead of the image.
  std::size_t detect(const ImageView& grey, PixelRect roi, BoundedVector<LineSegment>& out,
                     bool fine = false);

  const EdLinesParams& params() const noexcept { return params_; }
  // Edge thresholds for the next detect(): an image upsampled k× has k× weaker gradients per
  // pixel (the small-marker search, small_marker.h). The validation tables do not depend on them.
  void set_thresholds(int gradient, int anchor) noexcept {
    params_.gradient_threshold = gradient;
    params_.anchor_threshold = anchor;
  }
  const EdLinesStats& stats() const noexcept { return stats_; }
  int min_length_px(bool fine = false) const noexcept {
    return fine ? fine_.min_length : full_.min_length;
  }
  // Smallest aligned count for n samples to be meaningful (n+1 when none is).
  int min_aligned(int n, bool fine = false) const noexcept;

  // Working planes of the last detect(), valid inside its roi shrunk by 2 pixels: the smoothed
  // image ×16 and its Sobel gradients (×128 per DN/pixel).
  const Plane<std::uint16_t>& smoothed() const noexcept { return smooth_; }
  const Plane<std::int16_t>& gx() const noexcept { return gx_; }
  const Plane<std::int16_t>& gy() const noexcept { return gy_; }
  PixelRect last_roi() const noexcept { return roi_; }

 private:
  struct Pixel {
    std::int16_t x, y;
  };
  void smooth_and_gradient(const ImageView& grey, PixelRect roi);
  void find_anchors(PixelRect roi);
  int walk(int x, int y, int mx, int my, PixelRect roi);
  void fit_chain(const Pixel* px, int n, int chain, const ImageView& grey,
                 BoundedVector<LineSegment>& out);
  bool validate(LineSegment& s, const ImageView& grey) const;

  struct Tables {
    std::vector<std::int32_t> k;  // least aligned count by n, built at construction
    int min_length = 0;
  };
  static Tables build_tables(double test_pixels, int n_max, const EdLinesParams& p);

  int width_, height_;
  EdLinesParams params_;
  Tables full_, fine_;
  const Tables* active_ = &full_;
  int min_length_ = 0;         // of the active table
  Plane<std::uint16_t> hsum_;  // horizontal pass of the smoothing
  Plane<std::uint16_t> smooth_;
  Plane<std::int16_t> gx_, gy_;
  Plane<std::uint16_t> mag_;  // |gx|+|gy| in DN, 0 below the gradient threshold
  Plane<std::uint8_t> dir_;   // 1: horizontal edge (moves along x), 2: vertical edge
  Plane<std::uint8_t> edge_;
  BoundedVector<Pixel> anchors_;
  BoundedVector<Pixel> sorted_anchors_;
  std::vector<std::uint32_t> bucket_;      // counting sort of anchors by magnitude
  std::vector<std::uint8_t> anchor_mask_;  // one row's anchor test (find_anchors)
  BoundedVector<Pixel> chain_;             // pixels of all chains of the frame
  BoundedVector<Pixel> walk_buf_;          // first half of a chain, before reversal
  PixelRect roi_;
  EdLinesStats stats_;
};

}  // namespace deckhand::hmarker
