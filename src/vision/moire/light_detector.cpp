#include "vision/moire/light_detector.h"

#include <algorithm>
#include <cstring>

namespace deckhand::moire {

namespace {

constexpr int kMaxCandidates = 64;
constexpr int kJoinGap = 4;       // px: hits this close to a box extend it
constexpr int kRefineMargin = 3;  // px around the coarse box for the centroid pass

bool boxes_touch(const PixelRect& a, const PixelRect& b) {
  return a.x0 <= b.x1 + kJoinGap && b.x0 <= a.x1 + kJoinGap && a.y0 <= b.y1 + kJoinGap &&
         b.y0 <= a.y1 + kJoinGap;
}

}  // namespace

LightDetector::LightDetector(int width, int height, PixelFormat format,
                             LightDetectorSettings settings)
    : width_(width),
      height_(height),
      format_(format),
      settings_(settings),
      chroma_byte_(settings.colour == LightColour::kBlue ? 1 : 3),
      chroma_shift_(settings.colour == LightColour::kBlue ? 16 : 0),
      rgb_channel_(settings.colour == LightColour::kBlue ? 2 : 0) {}

int LightDetector::redness_at(const ImageView& image, int x, int y) const noexcept {
  const std::uint8_t* row = image.row(y);
  if (format_ == PixelFormat::kYuyv) {
    return static_cast<int>(row[4 * (x >> 1) + chroma_byte_]) - 128;
  }
  const std::uint8_t* p = row + 3 * x;
  const int c = rgb_channel_;
  return static_cast<int>(p[c]) - static_cast<int>(std::max(p[(c + 1) % 3], p[(c + 2) % 3]));
}

int LightDetector::detect(const ImageView& image, PixelRect roi, std::span<LightBlob> out,
                          bool* overflow) const noexcept {
  if (overflow != nullptr) {
    *overflow = false;
  }
  if (!supported() || !image.valid()) {
    return 0;
  }
  roi.x0 = std::clamp(roi.x0, 0, width_);
  roi.x1 = std::clamp(roi.x1, 0, width_);
  roi.y0 = std::clamp(roi.y0, 0, height_);
  roi.y1 = std::clamp(roi.y1, 0, height_);
  if (roi.empty()) {
    return 0;
  }
  std::array<PixelRect, kMaxCandidates> cand;
  int ncand = 0;
  bool over = false;
  int last = -1;  // the box the previous hit went to: consecutive hits usually share it
  const int thr = settings_.detect_threshold;

  auto add_hit = [&](int x, int y) {
    if (last >= 0) {
      PixelRect& b = cand[static_cast<std::size_t>(last)];
      if (x >= b.x0 - kJoinGap && x <= b.x1 + kJoinGap && y >= b.y0 - kJoinGap &&
          y <= b.y1 + kJoinGap) {
        b.x0 = std::min(b.x0, x);
        b.x1 = std::max(b.x1, x + 1);
        b.y0 = std::min(b.y0, y);
        b.y1 = std::max(b.y1, y + 1);
        return;
      }
    }
    for (int i = 0; i < ncand; ++i) {
      PixelRect& b = cand[static_cast<std::size_t>(i)];
      if (x >= b.x0 - kJoinGap && x <= b.x1 + kJoinGap && y >= b.y0 - kJoinGap &&
          y <= b.y1 + kJoinGap) {
        b.x0 = std::min(b.x0, x);
        b.x1 = std::max(b.x1, x + 1);
        b.y0 = std::min(b.y0, y);
        b.y1 = std::max(b.y1, y + 1);
        last = i;
        return;
      }
    }
    if (ncand == kMaxCandidates) {
      over = true;
      return;
    }
    cand[static_cast<std::size_t>(ncand)] = {x, y, x + 1, y + 1};
    last = ncand++;
  };

  const int step = std::max(1, settings_.coarse_step_rows);
  if (format_ == PixelFormat::kYuyv) {
    const int p0 = roi.x0 >> 1, p1 = (roi.x1 + 1) >> 1;
    const int vthr = std::clamp(128 + thr, 0, 255);
    // Little-endian Y0 U Y1 V: V is the top byte of the pair's 32-bit word, so "V > thr" is one
    // unsigned compare, and a block of 16 pairs is rejected with a vectorisable OR. (Blue
    // lights: U, byte 1, shifted up to the top byte.)
    const std::uint32_t lim = (static_cast<std::uint32_t>(vthr + 1) << 24) - 1u;
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "YUYV word trick assumes LE");
    for (int y = roi.y0; y < roi.y1; y += step) {
      const std::uint8_t* row = image.row(y);
      int p = p0;
      for (; p + 16 <= p1; p += 16) {
        std::uint32_t w[16];
        std::memcpy(w, row + 4 * p, sizeof w);
        unsigned any = 0;
        for (int k = 0; k < 16; ++k) {
          any |= (w[k] << chroma_shift_) > lim ? 1u : 0u;
        }
        if (any != 0) {
          for (int k = 0; k < 16; ++k) {
            if ((w[k] << chroma_shift_) > lim) {
              add_hit(2 * (p + k), y);
            }
          }
        }
      }
      for (; p < p1; ++p) {
        if (row[4 * p + chroma_byte_] > vthr) {
          add_hit(2 * p, y);
        }
      }
    }
  } else {
    for (int y = roi.y0; y < roi.y1; y += step) {
      const std::uint8_t* row = image.row(y);
      for (int x = roi.x0; x < roi.x1; x += 2) {
        const std::uint8_t* p = row + 3 * x;
        const int c = rgb_channel_;
        if (static_cast<int>(p[c]) - static_cast<int>(std::max(p[(c + 1) % 3], p[(c + 2) % 3])) >
            thr) {
          add_hit(x, y);
        }
      }
    }
  }

  // Boxes grown from different ends of one blob may overlap: merge until stable.
  for (bool merged = true; merged;) {
    merged = false;
    for (int i = 0; i < ncand && !merged; ++i) {
      for (int j = i + 1; j < ncand; ++j) {
        PixelRect& a = cand[static_cast<std::size_t>(i)];
        const PixelRect& b = cand[static_cast<std::size_t>(j)];
        if (boxes_touch(a, b)) {
          a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
               std::max(a.y1, b.y1)};
          cand[static_cast<std::size_t>(j)] = cand[static_cast<std::size_t>(ncand - 1)];
          --ncand;
          merged = true;
          break;
        }
      }
    }
  }

  std::array<LightBlob, kMaxCandidates> blobs;
  int nblobs = 0;
  for (int i = 0; i < ncand; ++i) {
    LightBlob b;
    const PixelRect& c = cand[static_cast<std::size_t>(i)];
    b.box = {std::max(0, c.x0 - kRefineMargin - 1), std::max(0, c.y0 - kRefineMargin - step),
             std::min(width_, c.x1 + kRefineMargin + 1),
             std::min(height_, c.y1 + kRefineMargin + step)};
    refine(image, b);
    if (b.area_px >= settings_.min_area_px && b.area_px <= settings_.max_area_px && b.weight > 0) {
      blobs[static_cast<std::size_t>(nblobs++)] = b;
    }
  }
  std::sort(blobs.begin(), blobs.begin() + nblobs, [](const LightBlob& a, const LightBlob& b) {
    if (a.weight != b.weight) {
      return a.weight > b.weight;
    }
    return a.centroid_px.y() != b.centroid_px.y() ? a.centroid_px.y() < b.centroid_px.y()
                                                  : a.centroid_px.x() < b.centroid_px.x();
  });
  const int n = std::min<int>(nblobs, static_cast<int>(out.size()));
  std::copy(blobs.begin(), blobs.begin() + n, out.begin());
  if (overflow != nullptr) {
    *overflow = over || nblobs > static_cast<int>(out.size());
  }
  return n;
}

void LightDetector::refine(const ImageView& image, LightBlob& b) const noexcept {
  const int thr = settings_.detect_threshold, floor = settings_.weight_floor;
  double sw = 0, sx = 0, sy = 0;
  int area = 0, peak = 0;
  int bx0 = width_, bx1 = -1, by0 = height_, by1 = -1;
  if (format_ == PixelFormat::kYuyv) {
    // One chroma sample per pixel pair, centred between the two pixels.
    const int p0 = b.box.x0 >> 1, p1 = (b.box.x1 + 1) >> 1;
    for (int y = b.box.y0; y < b.box.y1; ++y) {
      const std::uint8_t* v = image.row(y) + chroma_byte_;
      for (int p = p0; p < p1; ++p) {
        const int r = static_cast<int>(v[4 * p]) - 128;
        if (r > thr) {
          area += 2;
          peak = std::max(peak, r);
          bx0 = std::min(bx0, 2 * p);
          bx1 = std::max(bx1, 2 * p + 1);
          by0 = std::min(by0, y);
          by1 = std::max(by1, y);
        }
        if (r > floor) {
          const double w = 2.0 * (r - floor);
          sw += w;
          sx += w * (2 * p + 0.5);
          sy += w * y;
        }
      }
    }
  } else {
    for (int y = b.box.y0; y < b.box.y1; ++y) {
      for (int x = b.box.x0; x < b.box.x1; ++x) {
        const int r = redness_at(image, x, y);
        if (r > thr) {
          ++area;
          peak = std::max(peak, r);
          bx0 = std::min(bx0, x);
          bx1 = std::max(bx1, x);
          by0 = std::min(by0, y);
          by1 = std::max(by1, y);
        }
        if (r > floor) {
          const double w = r - floor;
          sw += w;
          sx += w * x;
          sy += w * y;
        }
      }
    }
  }
  b.area_px = area;
  b.peak = peak;
  b.weight = sw;
  if (sw > 0) {
    b.centroid_px = {sx / sw, sy / sw};
  }
  if (area > 0) {
    b.touches_border = bx0 <= 0 || by0 <= 0 || bx1 >= width_ - 1 || by1 >= height_ - 1;
    b.box = {bx0, by0, bx1 + 1, by1 + 1};
  }
}

}  // namespace deckhand::moire
