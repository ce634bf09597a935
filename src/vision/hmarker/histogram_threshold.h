#pragma once
// Two-peak histogram threshold (Lin et al. §3.2): the deck forms the dominant histogram peak, the
// paint (and other bright objects) a second peak on the marker's side of it; the threshold is the
// mean of the two peak intensities. When there is no second peak worth the name — the valley
// between the candidates is not deep enough, the peaks are too close, or the second mode holds
// too few pixels — the histogram is "not bimodal": the result says so (the estimator raises
// kFlagNotBimodal) and the threshold falls back to Otsu's, which always exists and separates the
// two classes best in the least-squares sense.
//
// Reentrant; no allocation.
#include <array>
#include <cstdint>

#include "core/image.h"
#include "targets/target_file.h"
#include "vision/hmarker/image_buffers.h"

namespace deckhand::hmarker {

struct TwoPeakParams {
  int sample_step = 2;               // every n-th pixel of every n-th row
  int smooth_radius_dn = 3;          // box filter applied twice (a triangle of ±2r)
  int min_separation_dn = 24;        // peaks closer than this are one mode
  double max_valley_ratio = 0.6;     // valley height / marker peak height
  double min_mode_fraction = 0.002;  // marker side of the valley: at least this share of samples
};

enum class ThresholdMethod : std::uint8_t { kTwoPeak, kOtsu, kFlat };

struct ThresholdResult {
  // A pixel belongs to the marker's class when it is on the marker's side of the threshold:
  // value > threshold_dn for light-on-dark, value < threshold_dn for dark-on-light.
  int threshold_dn = 128;
  ThresholdMethod method = ThresholdMethod::kFlat;
  int background_peak_dn = -1;
  int marker_peak_dn = -1;
  double valley_ratio = 1.0;
  std::uint32_t samples = 0;
  bool bimodal() const noexcept { return method == ThresholdMethod::kTwoPeak; }
};

using Histogram = std::array<std::uint32_t, 256>;

Histogram grey_histogram(const ImageView& grey, PixelRect rect, int step) noexcept;
ThresholdResult two_peak_threshold(const Histogram& hist, MarkerPolarity polarity,
                                   const TwoPeakParams& params) noexcept;
inline ThresholdResult two_peak_threshold(const ImageView& grey, PixelRect rect,
                                          MarkerPolarity polarity,
                                          const TwoPeakParams& params) noexcept {
  return two_peak_threshold(grey_histogram(grey, rect, params.sample_step), polarity, params);
}
// Otsu's threshold of a histogram (the t maximising the between-class variance of ≤t vs >t).
int otsu_threshold(const Histogram& hist) noexcept;

inline bool is_marker_class(int value, const ThresholdResult& t, MarkerPolarity p) noexcept {
  return p == MarkerPolarity::kLightOnDark ? value > t.threshold_dn : value < t.threshold_dn;
}

}  // namespace deckhand::hmarker
