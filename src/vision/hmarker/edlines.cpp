#include "vision/hmarker/edlines.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace deckhand::hmarker {

namespace {

constexpr std::uint8_t kHorizontalEdge = 1;  // the edge runs along x (gradient mostly along y)
constexpr std::uint8_t kVerticalEdge = 2;

// Running sums for a total-least-squares line fit, relative to an origin near the data.
struct LineSums {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  void add(double x, double y) {
    n += 1;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
  }
};

struct FittedLine {
  Vec2 centre = Vec2::Zero();
  Vec2 dir = Vec2::UnitX();  // unit
  Vec2 normal = Vec2::UnitY();
  double distance(const Vec2& p) const { return std::abs(normal.dot(p - centre)); }
};

// Principal direction of the 2×2 scatter matrix, in closed form (sqrt only).
FittedLine fit(const LineSums& s) {
  FittedLine f;
  const double mx = s.sx / s.n, my = s.sy / s.n;
  const double a = s.sxx / s.n - mx * mx;
  const double b = s.sxy / s.n - mx * my;
  const double c = s.syy / s.n - my * my;
  const double half = 0.5 * (a - c);
  const double lambda = 0.5 * (a + c) + std::sqrt(half * half + b * b);
  Vec2 v1{b, lambda - a}, v2{lambda - c, b};
  Vec2 v = v1.squaredNorm() > v2.squaredNorm() ? v1 : v2;
  const double nv = v.norm();
  if (nv > 0) {
    v /= nv;
  } else {
    v = Vec2::UnitX();
  }
  f.centre = {mx, my};
  f.dir = v;
  f.normal = {-v.y(), v.x()};
  return f;
}

// One row of the 3×3 Sobel over the smoothed plane: gx, gy, |gx|+|gy| (×1/16, zeroed below thr)
// and the edge direction. A function of its own so that the distinct planes' rows are
// __restrict parameters: GCC then vectorises the loop (as a loop body it needs more run-time
// alias checks than it will emit and stays scalar).
void sobel_row(const std::uint16_t* __restrict a, const std::uint16_t* __restrict b,
               const std::uint16_t* __restrict c, std::int16_t* __restrict ox,
               std::int16_t* __restrict oy, std::uint16_t* __restrict om,
               std::uint8_t* __restrict od, int x0, int x1, int thr) {
  for (int x = x0; x < x1; ++x) {
    const int gx = (a[x + 1] + 2 * b[x + 1] + c[x + 1]) - (a[x - 1] + 2 * b[x - 1] + c[x - 1]);
    const int gy = (c[x - 1] + 2 * c[x] + c[x + 1]) - (a[x - 1] + 2 * a[x] + a[x + 1]);
    ox[x] = static_cast<std::int16_t>(gx);
    oy[x] = static_cast<std::int16_t>(gy);
    const int agx = std::abs(gx), agy = std::abs(gy);
    const int m = (agx + agy) >> 4;
    om[x] = static_cast<std::uint16_t>(m >= thr ? m : 0);
    od[x] = agx >= agy ? kVerticalEdge : kHorizontalEdge;
  }
}

// One row of the anchor test (a gradient peak across the edge by at least a_thr) as a 0/1 mask,
// branch-free so that GCC vectorises it (the planes' rows are __restrict, as in sobel_row).
void anchor_row(const std::uint16_t* __restrict up, const std::uint16_t* __restrict m,
                const std::uint16_t* __restrict dn, const std::uint8_t* __restrict d,
                std::uint8_t* __restrict out, int x0, int x1, int a_thr) {
  for (int x = x0; x < x1; ++x) {
    const int g = m[x], above = up[x], below = dn[x], left = m[x - 1], right = m[x + 1];
    const bool across_y = d[x] == kHorizontalEdge;  // every load unconditional: a select
    const int n1 = across_y ? above : left;
    const int n2 = across_y ? below : right;
    out[x] = static_cast<std::uint8_t>((g != 0) & (g - n1 >= a_thr) & (g - n2 >= a_thr));
  }
}

}  // namespace

EdLinesDetector::EdLinesDetector(int width, int height, const EdLinesParams& params)
    : width_(width),
      height_(height),
      params_(params),
      hsum_(width, height),
      smooth_(width, height),
      gx_(width, height),
      gy_(width, height),
      mag_(width, height),
      dir_(width, height),
      edge_(width, height),
      anchors_(static_cast<std::size_t>(width) * height / 4 + 16),
      sorted_anchors_(static_cast<std::size_t>(width) * height / 4 + 16),
      bucket_(4096 + 1, 0),
      anchor_mask_(static_cast<std::size_t>(width), 0),
      chain_(params.max_chain_pixels),
      walk_buf_(static_cast<std::size_t>(width) * height / 2 + 16) {
  const int n_max =
      static_cast<int>(std::sqrt(double(width) * width + double(height) * height)) + 4;
  full_ = build_tables(double(width) * height, n_max, params);
  const double f = params.fine_test_size_px;
  fine_ = build_tables(f * f, n_max, params);
  min_length_ = full_.min_length;
}

EdLinesDetector::Tables EdLinesDetector::build_tables(double test_pixels, int n_max,
                                                      const EdLinesParams& params) {
  // k[n] = the least k with (test_pixels)² · P[Bin(n, p) ≥ k] ≤ ε.
  Tables t;
  const double p = params.aligned_fraction;
  const double tests = test_pixels * test_pixels;
  const double threshold = std::pow(10.0, params.log10_epsilon) / tests;
  t.k.assign(static_cast<std::size_t>(n_max) + 1, 0);
  std::vector<double> pmf(static_cast<std::size_t>(n_max) + 1);
  for (int n = 0; n <= n_max; ++n) {
    double q = 1.0;
    for (int i = 0; i < n; ++i) {
      q *= (1.0 - p);
    }
    pmf[0] = q;
    for (int i = 0; i < n; ++i) {
      pmf[static_cast<std::size_t>(i + 1)] =
          pmf[static_cast<std::size_t>(i)] * (double(n - i) / double(i + 1)) * (p / (1.0 - p));
    }
    double tail = 0;
    int k_min = n + 1;
    for (int k = n; k >= 0; --k) {
      tail += pmf[static_cast<std::size_t>(k)];
      if (tail > threshold) {
        break;
      }
      k_min = k;
    }
    t.k[static_cast<std::size_t>(n)] = k_min;
  }
  t.min_length = params.min_length_px;
  if (t.min_length <= 0) {
    for (int n = 2; n <= n_max; ++n) {
      if (t.k[static_cast<std::size_t>(n)] <= n) {
        t.min_length = n;
        break;
      }
    }
  }
  t.min_length = std::max(t.min_length, 4);
  return t;
}

int EdLinesDetector::min_aligned(int n, bool fine) const noexcept {
  const Tables& t = fine ? fine_ : full_;
  if (n < 0) {
    return 1;
  }
  if (static_cast<std::size_t>(n) >= t.k.size()) {
    // Longer than the diagonal: extrapolate at the last table rate (never reached in-image).
    const int last = static_cast<int>(t.k.size()) - 1;
    return t.k.back() + static_cast<int>(params_.aligned_fraction * (n - last)) + 1;
  }
  return t.k[static_cast<std::size_t>(n)];
}

void EdLinesDetector::smooth_and_gradient(const ImageView& grey, PixelRect roi) {
  const int x0 = roi.x0, x1 = roi.x1, y0 = roi.y0, y1 = roi.y1;
  for (int y = y0; y < y1; ++y) {
    std::memset(mag_.row(y) + x0, 0, static_cast<std::size_t>(x1 - x0) * sizeof(std::uint16_t));
    std::memset(edge_.row(y) + x0, 0, static_cast<std::size_t>(x1 - x0));
  }
  // [1 4 6 4 1] ⊗ [1 4 6 4 1] / 256, kept ×16 (1/16 DN resolution).
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* s = grey.row(y);
    std::uint16_t* h = hsum_.row(y);
    for (int x = x0 + 2; x < x1 - 2; ++x) {
      h[x] = static_cast<std::uint16_t>(s[x - 2] + 4 * (s[x - 1] + s[x + 1]) + 6 * s[x] + s[x + 2]);
    }
  }
  for (int y = y0 + 2; y < y1 - 2; ++y) {
    const std::uint16_t* a = hsum_.row(y - 2);
    const std::uint16_t* b = hsum_.row(y - 1);
    const std::uint16_t* c = hsum_.row(y);
    const std::uint16_t* d = hsum_.row(y + 1);
    const std::uint16_t* e = hsum_.row(y + 2);
    std::uint16_t* o = smooth_.row(y);
    for (int x = x0 + 2; x < x1 - 2; ++x) {
      const std::uint32_t v = a[x] + 4u * (b[x] + d[x]) + 6u * c[x] + e[x];
      o[x] = static_cast<std::uint16_t>((v + 8) >> 4);
    }
  }
  const int thr = params_.gradient_threshold;
  for (int y = y0 + 3; y < y1 - 3; ++y) {
    sobel_row(smooth_.row(y - 1), smooth_.row(y), smooth_.row(y + 1), gx_.row(y), gy_.row(y),
              mag_.row(y), dir_.row(y), x0 + 3, x1 - 3, thr);
  }
}

void EdLinesDetector::find_anchors(PixelRect roi) {
  anchors_.clear();
  const int a_thr = params_.anchor_threshold;
  const int step = std::max(1, params_.scan_interval);
  std::fill(bucket_.begin(), bucket_.end(), 0u);
  for (int y = roi.y0 + 4; y < roi.y1 - 4; y += step) {
    const std::uint16_t* up = mag_.row(y - 1);
    const std::uint16_t* m = mag_.row(y);
    const std::uint16_t* dn = mag_.row(y + 1);
    const std::uint8_t* d = dir_.row(y);
    const auto add = [&](int x) {
      if (anchors_.push_back({static_cast<std::int16_t>(x), static_cast<std::int16_t>(y)})) {
        ++bucket_[static_cast<std::size_t>(std::min<int>(m[x], 4096))];
      }
    };
    const int xa = roi.x0 + 4, xb = roi.x1 - 4;
    if (step == 1) {
      // The row's test vectorised into a mask, then the mask scanned 8 bytes at a time (most
      // of a frame has no gradient): the same anchors in the same raster order.
      std::uint8_t* mask = anchor_mask_.data();
      anchor_row(up, m, dn, d, mask, xa, xb, a_thr);
      int x = xa;
      while (x < xb) {
        if (x + 8 <= xb) {
          std::uint64_t w = 0;
          std::memcpy(&w, mask + x, sizeof w);
          if (w == 0) {
            x += 8;
            continue;
          }
        }
        if (mask[x] != 0) {
          add(x);
        }
        ++x;
      }
      continue;
    }
    for (int x = xa; x < xb; x += step) {
      const int g = m[x];
      if (g == 0) {
        continue;
      }
      bool anchor;
      if (d[x] == kHorizontalEdge) {
        anchor = g - up[x] >= a_thr && g - dn[x] >= a_thr;
      } else {
        anchor = g - m[x - 1] >= a_thr && g - m[x + 1] >= a_thr;
      }
      if (anchor) {
        add(x);
      }
    }
  }
  // Counting sort, strongest first; equal magnitudes keep raster order (deterministic).
  std::uint32_t pos = 0;
  for (int g = 4096; g >= 0; --g) {
    const std::uint32_t c = bucket_[static_cast<std::size_t>(g)];
    bucket_[static_cast<std::size_t>(g)] = pos;
    pos += c;
  }
  sorted_anchors_.clear();
  for (std::size_t i = 0; i < anchors_.size(); ++i) {
    sorted_anchors_.push_back(anchors_[i]);  // fills to the same size, order fixed below
  }
  for (std::size_t i = 0; i < anchors_.size(); ++i) {
    const Pixel p = anchors_[i];
    const int g = std::min<int>(mag_.at(p.x, p.y), 4096);
    sorted_anchors_[bucket_[static_cast<std::size_t>(g)]++] = p;
  }
  stats_.anchors = static_cast<std::uint32_t>(anchors_.size());
}

// Follows the gradient ridge from (x, y) (already marked) starting in direction (dx, dy); appends
// to walk_buf_. Returns the number of pixels added.
int EdLinesDetector::walk(int x, int y, int mx, int my, PixelRect /*roi*/) {
  // (mx, my): the last step actually taken (diagonals included). A horizontal-edge pixel moves
  // along x and a vertical-edge pixel along y; when the edge turns from one kind to the other
  // the walk keeps the sign of the last step on the new axis, so it never turns back on itself
  // along diagonal edges. Only a step that had no component on the new axis needs a choice, by
  // the stronger side.
  int added = 0;
  for (;;) {
    const std::uint8_t d = dir_.at(x, y);
    int cx[3], cy[3];
    if (d == kHorizontalEdge) {
      int dx = mx;
      if (dx == 0) {
        const int left =
            std::max({mag_.at(x - 1, y - 1), mag_.at(x - 1, y), mag_.at(x - 1, y + 1)});
        const int right =
            std::max({mag_.at(x + 1, y - 1), mag_.at(x + 1, y), mag_.at(x + 1, y + 1)});
        dx = right > left ? 1 : -1;
      }
      cx[0] = cx[1] = cx[2] = x + dx;
      cy[0] = y;
      cy[1] = y - 1;
      cy[2] = y + 1;
    } else {
      int dy = my;
      if (dy == 0) {
        const int upper =
            std::max({mag_.at(x - 1, y - 1), mag_.at(x, y - 1), mag_.at(x + 1, y - 1)});
        const int lower =
            std::max({mag_.at(x - 1, y + 1), mag_.at(x, y + 1), mag_.at(x + 1, y + 1)});
        dy = lower > upper ? 1 : -1;
      }
      cy[0] = cy[1] = cy[2] = y + dy;
      cx[0] = x;
      cx[1] = x - 1;
      cx[2] = x + 1;
    }
    int best = 0;
    int best_g = mag_.at(cx[0], cy[0]);
    for (int i = 1; i < 3; ++i) {
      const int g = mag_.at(cx[i], cy[i]);
      if (g > best_g) {
        best_g = g;
        best = i;
      }
    }
    if (best_g == 0 || edge_.at(cx[best], cy[best])) {
      return added;
    }
    mx = cx[best] - x;
    my = cy[best] - y;
    x = cx[best];
    y = cy[best];
    edge_.at(x, y) = 1;
    if (!walk_buf_.push_back({static_cast<std::int16_t>(x), static_cast<std::int16_t>(y)})) {
      ++stats_.overflow;
      return added;
    }
    ++added;
  }
}

void EdLinesDetector::fit_chain(const Pixel* px, int n, int chain, const ImageView& grey,
                                BoundedVector<LineSegment>& out) {
  const int L = min_length_;
  const double tol = params_.line_fit_error_px;
  const double ox = px[0].x, oy = px[0].y;
  auto P = [&](int i) { return Vec2{px[i].x - ox, px[i].y - oy}; };
  int i = 0;
  while (n - i >= L) {
    LineSums s;
    for (int k = i; k < i + L; ++k) {
      s.add(px[k].x - ox, px[k].y - oy);
    }
    FittedLine f = fit(s);
    double worst = 0;
    for (int k = i; k < i + L; ++k) {
      worst = std::max(worst, f.distance(P(k)));
    }
    if (worst > tol) {
      ++i;
      continue;
    }
    int last = i + L - 1;
    int misses = 0;
    int since_fit = 0;
    for (int k = i + L; k < n; ++k) {
      const Vec2 p = P(k);
      if (f.distance(p) <= tol) {
        s.add(p.x(), p.y());
        last = k;
        misses = 0;
        if (++since_fit >= 4) {
          f = fit(s);
          since_fit = 0;
        }
      } else if (++misses > 2) {
        break;
      }
    }
    f = fit(s);
    ++stats_.candidates;
    LineSegment seg;
    const Vec2 a = P(i), b = P(last);
    const Vec2 origin{ox, oy};
    seg.p0 = origin + f.centre + f.dir * f.dir.dot(a - f.centre);
    seg.p1 = origin + f.centre + f.dir * f.dir.dot(b - f.centre);
    seg.length_px = (seg.p1 - seg.p0).norm();
    seg.normal = f.normal;
    seg.pixels = static_cast<std::int32_t>(s.n);
    seg.chain = chain;
    if (seg.length_px >= L - 1 && (!params_.validate || validate(seg, grey))) {
      if (!out.push_back(seg)) {
        ++stats_.overflow;
      }
    } else {
      ++stats_.rejected;
    }
    i = last + 1;
  }
}

bool EdLinesDetector::validate(LineSegment& s, const ImageView& grey) const {
  // Raw-image Sobel gradient at the nearest pixel of n samples along the segment; alignment with
  // the normal within p·π, counted for both polarities (the segment takes the better one).
  const int n = static_cast<int>(s.length_px + 0.5) + 1;
  const double cos_tol = std::cos(params_.aligned_fraction * 3.14159265358979323846);
  int pos = 0, neg = 0;
  const Vec2 step = (s.p1 - s.p0) / double(n - 1);
  for (int i = 0; i < n; ++i) {
    const Vec2 p = s.p0 + step * double(i);
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    if (x < 1 || y < 1 || x >= grey.width - 1 || y >= grey.height - 1) {
      continue;
    }
    const std::uint8_t* a = grey.row(y - 1);
    const std::uint8_t* b = grey.row(y);
    const std::uint8_t* c = grey.row(y + 1);
    const int gx = (a[x + 1] + 2 * b[x + 1] + c[x + 1]) - (a[x - 1] + 2 * b[x - 1] + c[x - 1]);
    const int gy = (c[x - 1] + 2 * c[x] + c[x + 1]) - (a[x - 1] + 2 * a[x] + a[x + 1]);
    if (gx == 0 && gy == 0) {
      continue;
    }
    const double dot = gx * s.normal.x() + gy * s.normal.y();
    const double norm = std::sqrt(double(gx) * gx + double(gy) * gy);
    if (dot >= norm * cos_tol) {
      ++pos;
    } else if (-dot >= norm * cos_tol) {
      ++neg;
    }
  }
  if (neg > pos) {
    s.normal = -s.normal;
  }
  s.aligned = std::max(pos, neg);
  return s.aligned >= min_aligned(n, active_ == &fine_);
}

std::size_t EdLinesDetector::detect(const ImageView& grey, PixelRect roi,
                                    BoundedVector<LineSegment>& out, bool fine) {
  out.clear();
  active_ = fine ? &fine_ : &full_;
  min_length_ = active_->min_length;
  stats_ = {};
  roi = roi.clipped(std::min(grey.width, width_), std::min(grey.height, height_));
  roi_ = roi;
  if (roi.width() < 16 || roi.height() < 16) {
    return 0;
  }
  smooth_and_gradient(grey, roi);
  find_anchors(roi);
  chain_.clear();
  int chain_id = 0;
  for (const Pixel& a : sorted_anchors_) {
    if (edge_.at(a.x, a.y)) {
      continue;
    }
    edge_.at(a.x, a.y) = 1;
    walk_buf_.clear();
    const bool horizontal = dir_.at(a.x, a.y) == kHorizontalEdge;
    walk(a.x, a.y, horizontal ? -1 : 0, horizontal ? 0 : -1, roi);
    const std::size_t first_half = walk_buf_.size();
    const std::size_t start = chain_.size();
    for (std::size_t k = first_half; k-- > 0;) {
      chain_.push_back(walk_buf_[k]);
    }
    chain_.push_back(a);
    walk_buf_.clear();
    walk(a.x, a.y, horizontal ? 1 : 0, horizontal ? 0 : 1, roi);
    for (std::size_t k = 0; k < walk_buf_.size(); ++k) {
      chain_.push_back(walk_buf_[k]);
    }
    const std::size_t len = chain_.size() - start;
    if (chain_.full()) {
      ++stats_.overflow;
      break;
    }
    if (static_cast<int>(len) < min_length_) {
      chain_.resize_down(start);  // marks stay: short chains are still edges
      continue;
    }
    ++stats_.chains;
    fit_chain(chain_.data() + start, static_cast<int>(len), chain_id++, grey, out);
    chain_.resize_down(start);  // the pixels are fitted; reuse the space
  }
  return out.size();
}

}  // namespace deckhand::hmarker
