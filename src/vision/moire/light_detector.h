#pragma once
// Finds the target's red (or blue) lights in a YUYV or RGB24 frame (paper §IV: "finds the red
// dots").
//
// Redness is chroma, not brightness, so the white grating windows and the black board never
// trigger it: YUYV uses V − 128 (one value per pixel pair, which is what the sensor delivers),
// RGB24 uses R − max(G, B). A coarse pass tests every second row and every pixel pair against
// `detect_threshold`; each hit grows a blob box; a fine pass over each box computes the
// sub-pixel centroid weighted by (redness − weight_floor)⁺ at full resolution.
//
// Thread model: a LightDetector is thread-bound (it owns scratch arrays sized at construction);
// detect() does not allocate.
#include <array>
#include <cstdint>
#include <span>

#include "core/image.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::moire {

struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) × [y0, y1)
  bool empty() const noexcept { return x1 <= x0 || y1 <= y0; }
};

struct LightBlob {
  Vec2 centroid_px = Vec2::Zero();  // distorted pixel coordinates (SPEC §2 convention)
  double weight = 0;                // Σ (redness − floor), a brightness figure
  int area_px = 0;                  // pixels above detect_threshold
  int peak = 0;                     // highest redness
  PixelRect box;
  bool touches_border = false;  // clipped by the image edge: centroid unreliable
};

struct LightDetectorSettings {
  int detect_threshold = 30;  // redness that starts a blob
  int weight_floor = 12;      // redness below this carries no centroid weight
  int min_area_px = 4;
  int max_area_px = 6000;
  int coarse_step_rows = 2;  // rows skipped by the coarse pass (lights are ≥ 6 px across)
  // The lights' colour (the target file's light_colour): red is V − 128 / R − max(G, B), blue
  // U − 128 / B − max(R, G) — a nested target's inner cell has blue lights (SPEC §8).
  LightColour colour = LightColour::kRed;
};

class LightDetector {
 public:
  static constexpr int kMaxBlobs = 24;

  LightDetector(int width, int height, PixelFormat format, LightDetectorSettings settings = {});

  // True when the format carries colour (GREY cannot show red lights).
  bool supported() const noexcept { return format_ != PixelFormat::kGrey; }
  // Blobs inside `roi` (clipped to the image), strongest first; returns how many were written.
  // `overflow` (optional) is set when more candidates existed than kMaxBlobs.
  int detect(const ImageView& image, PixelRect roi, std::span<LightBlob> out,
             bool* overflow = nullptr) const noexcept;
  PixelRect full_frame() const noexcept { return {0, 0, width_, height_}; }

 private:
  int redness_at(const ImageView& image, int x, int y) const noexcept;
  void refine(const ImageView& image, LightBlob& blob) const noexcept;

  int width_;
  int height_;
  PixelFormat format_;
  LightDetectorSettings settings_;
  int chroma_byte_ = 3;   // YUYV: V (red) or U (blue) in the Y0 U Y1 V pair
  int chroma_shift_ = 0;  // ... moved to the top byte of the pair's 32-bit word
  int rgb_channel_ = 0;   // RGB24: R (red) or B (blue)
};

}  // namespace deckhand::moire
