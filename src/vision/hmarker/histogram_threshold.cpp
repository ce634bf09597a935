#include "vision/hmarker/histogram_threshold.h"

#include <algorithm>

namespace deckhand::hmarker {

Histogram grey_histogram(const ImageView& grey, PixelRect rect, int step) noexcept {
  Histogram h{};
  rect = rect.clipped(grey.width, grey.height);
  step = std::max(step, 1);
  for (int y = rect.y0; y < rect.y1; y += step) {
    const std::uint8_t* r = grey.row(y);
    for (int x = rect.x0; x < rect.x1; x += step) {
      ++h[r[x]];
    }
  }
  return h;
}

int otsu_threshold(const Histogram& hist) noexcept {
  double total = 0, sum = 0;
  for (int i = 0; i < 256; ++i) {
    total += hist[static_cast<std::size_t>(i)];
    sum += static_cast<double>(i) * hist[static_cast<std::size_t>(i)];
  }
  if (total == 0) {
    return 128;
  }
  double w0 = 0, sum0 = 0, best = -1;
  int best_t = 128;
  for (int t = 0; t < 255; ++t) {
    w0 += hist[static_cast<std::size_t>(t)];
    sum0 += static_cast<double>(t) * hist[static_cast<std::size_t>(t)];
    const double w1 = total - w0;
    if (w0 == 0 || w1 == 0) {
      continue;
    }
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = t;
    }
  }
  return best_t;
}

namespace {

// Box filter of radius r over 256 bins, edges clamped.
void box(const std::array<double, 256>& in, std::array<double, 256>& out, int r) {
  for (int i = 0; i < 256; ++i) {
    double s = 0;
    for (int k = -r; k <= r; ++k) {
      s += in[static_cast<std::size_t>(std::clamp(i + k, 0, 255))];
    }
    out[static_cast<std::size_t>(i)] = s / (2 * r + 1);
  }
}

}  // namespace

ThresholdResult two_peak_threshold(const Histogram& hist_in, MarkerPolarity polarity,
                                   const TwoPeakParams& params) noexcept {
  // Work in "marker is brighter" orientation; mirror for dark-on-light.
  const bool mirror = polarity == MarkerPolarity::kDarkOnLight;
  std::array<double, 256> a{}, s{};
  ThresholdResult r;
  for (int i = 0; i < 256; ++i) {
    const std::uint32_t c = hist_in[static_cast<std::size_t>(mirror ? 255 - i : i)];
    a[static_cast<std::size_t>(i)] = c;
    r.samples += c;
  }
  if (r.samples == 0) {
    return r;
  }
  box(a, s, params.smooth_radius_dn);
  box(s, a, params.smooth_radius_dn);
  const auto& sm = a;
  auto unmirror = [&](int i) { return mirror ? 255 - i : i; };

  int bg = 0;
  for (int i = 1; i < 256; ++i) {
    if (sm[static_cast<std::size_t>(i)] > sm[static_cast<std::size_t>(bg)]) {
      bg = i;
    }
  }
  // The marker peak: the local maximum brighter than the background with the greatest
  // prominence over the valley that separates it from the background peak.
  int best = -1;
  double best_prom = 0, best_valley = 0;
  double valley = sm[static_cast<std::size_t>(bg)];
  int valley_at = bg;
  for (int i = bg + 1; i < 256; ++i) {
    const double v = sm[static_cast<std::size_t>(i)];
    if (v < valley) {
      valley = v;
      valley_at = i;
    }
    const bool is_max = v > 0 && v >= sm[static_cast<std::size_t>(i - 1)] &&
                        (i == 255 || v > sm[static_cast<std::size_t>(i + 1)]);
    if (!is_max || i - bg < params.min_separation_dn) {
      continue;
    }
    const double prom = v - valley;
    if (prom > best_prom) {
      best_prom = prom;
      best = i;
      best_valley = valley;
    }
  }
  (void)valley_at;
  r.background_peak_dn = unmirror(bg);
  bool bimodal = false;
  if (best >= 0) {
    r.marker_peak_dn = unmirror(best);
    r.valley_ratio = best_valley / sm[static_cast<std::size_t>(best)];
    // Mass on the marker's side of the valley minimum between the two peaks.
    int vmin = bg;
    for (int i = bg; i <= best; ++i) {
      if (sm[static_cast<std::size_t>(i)] <= sm[static_cast<std::size_t>(vmin)]) {
        vmin = i;
      }
    }
    double mass = 0;
    for (int i = vmin; i < 256; ++i) {
      mass += hist_in[static_cast<std::size_t>(unmirror(i))];
    }
    bimodal = r.valley_ratio <= params.max_valley_ratio &&
              mass >= params.min_mode_fraction * static_cast<double>(r.samples);
  }
  if (bimodal) {
    r.method = ThresholdMethod::kTwoPeak;
    r.threshold_dn = (r.background_peak_dn + r.marker_peak_dn + 1) / 2;
    return r;
  }
  // Not bimodal: Otsu's split of the whole histogram. A flat image (one grey level) keeps the
  // threshold just past the background so that nothing is marker.
  int lo = 255, hi = 0;
  for (int i = 0; i < 256; ++i) {
    if (hist_in[static_cast<std::size_t>(i)] != 0) {
      lo = std::min(lo, i);
      hi = std::max(hi, i);
    }
  }
  if (hi - lo < 2) {
    r.method = ThresholdMethod::kFlat;
    r.threshold_dn = mirror ? std::max(lo - 1, 0) : std::min(hi + 1, 255);
    return r;
  }
  r.method = ThresholdMethod::kOtsu;
  // Otsu's t splits ≤t / >t; for dark-on-light the marker class is < threshold.
  const int t = otsu_threshold(hist_in);
  r.threshold_dn = mirror ? t + 1 : t;
  return r;
}

}  // namespace deckhand::hmarker
