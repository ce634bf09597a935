#include "vision/hmarker/cascade_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

namespace deckhand::hmarker {

ImageView CalibrationFrame::view() const noexcept {
  return make_view(grey, PixelFormat::kGrey, width, height);
}

int CalibrationFrame::h_points() const noexcept {
  return static_cast<int>(std::count(on_h.begin(), on_h.end(), std::uint8_t{1}));
}

namespace {

double distance_to_edge(const Vec2& p, const Vec2& a, const Vec2& b) noexcept {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// The q-quantile of v (the smallest value with at least q of the samples at or below it).
double quantile(std::vector<double> v, double q) {
  if (v.empty()) {
    return 0;
  }
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  const auto i = static_cast<std::ptrdiff_t>(std::ceil(q * n)) - 1;
  return v[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, std::ssize(v) - 1))];
}

struct LinearFit {
  double a = 0, c = 0, sse = std::numeric_limits<double>::infinity();
};

LinearFit fit_for_b(std::span<const double> h, std::span<const double> y, double b) {
  // y = a·x + c with x = 1/(h + b); centred sums for conditioning.
  const double n = static_cast<double>(h.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    mx += 1.0 / (h[i] + b);
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double dx = 1.0 / (h[i] + b) - mx;
    sxx += dx * dx;
    sxy += dx * (y[i] - my);
  }
  LinearFit f;
  f.a = sxx > 0 ? sxy / sxx : 0.0;
  f.c = my - f.a * mx;
  f.sse = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double r = f.a / (h[i] + b) + f.c - y[i];
    f.sse += r * r;
  }
  return f;
}

// The cluster of `labels` holding most of the H's points (−1 when none holds any).
std::int32_t h_cluster(std::span<const std::int32_t> labels, std::span<const std::uint8_t> on_h,
                       std::size_t n_clusters) {
  std::vector<int> count(n_clusters, 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (on_h[i] && labels[i] >= 0) {
      ++count[static_cast<std::size_t>(labels[i])];
    }
  }
  std::int32_t best = -1;
  int best_n = 0;
  for (std::size_t c = 0; c < n_clusters; ++c) {
    if (count[c] > best_n) {
      best_n = count[c];
      best = static_cast<std::int32_t>(c);
    }
  }
  return best;
}

// The cascade's ROI for a cluster centre (cascade.cpp: integer centre, integer half side).
PixelRect cascade_roi(const Vec2& centre, double side) {
  const int half = static_cast<int>(side / 2);
  const int cx = static_cast<int>(centre.x()), cy = static_cast<int>(centre.y());
  return {cx - half, cy - half, cx + half, cy + half};
}

// Layer 2's measurement, as cascade.cpp makes it: the marker-class share over every other
// pixel of every other row of the clipped ROI, with the ROI's own two-peak threshold (or the
// frame's). Negative when the clipped ROI is too small to measure (the cascade rejects it).
double white_ratio(const CalibrationFrame& f, const PixelRect& roi, bool local_threshold) {
  const ImageView grey = f.view();
  const PixelRect r = roi.clipped(grey.width, grey.height);
  if (r.width() < 4 || r.height() < 4) {
    return -1;
  }
  const ThresholdResult thr =
      local_threshold ? two_peak_threshold(grey, r, f.polarity, {}) : f.threshold;
  std::uint32_t white = 0, total = 0;
  for (int y = r.y0; y < r.y1; y += 2) {
    const std::uint8_t* row = grey.row(y);
    for (int x = r.x0; x < r.x1; x += 2) {
      white += is_marker_class(row[x], thr, f.polarity);
      ++total;
    }
  }
  return total ? double(white) / total : 0.0;
}

void check_inputs(std::span<const double> h, std::span<const double> y) {
  if (h.size() != y.size()) {
    throw std::invalid_argument("fit_cascade_curve: h and y differ in length");
  }
  std::vector<double> distinct(h.begin(), h.end());
  for (double v : distinct) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw std::invalid_argument("fit_cascade_curve: altitudes must be positive");
    }
  }
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (distinct.size() < 3) {
    throw std::invalid_argument("fit_cascade_curve: needs samples at three or more altitudes");
  }
}

}  // namespace

bool segment_on_outline(const IdealSegment& s, const std::array<Vec2, 12>& outline_px,
                        double tol_px) noexcept {
  if (!(s.length > 0)) {
    return false;
  }
  const Vec2 d = (s.b - s.a) / s.length;
  // 12°: EDLines' fits follow an edge to well under a degree; the slack is for short segments
  // at the corners, whose direction the blur bends.
  const double max_sin = std::sin(12.0 * kPi / 180.0);
  const std::array<Vec2, 12>& v = outline_px;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    const Vec2 e = b - a;
    const double el = e.norm();
    if (!(el > 0)) {
      continue;
    }
    const double cross = std::abs(d.x() * e.y() - d.y() * e.x()) / el;
    if (cross <= max_sin && distance_to_edge(s.a, a, b) <= tol_px &&
        distance_to_edge(s.b, a, b) <= tol_px) {
      return true;
    }
  }
  return false;
}

CalibrationFrame capture_calibration_frame(HMarkerDetector& detector, const ImageView& grey,
                                           double altitude_m,
                                           const std::array<Vec2, 12>* outline_px, double tol_px) {
  // The cascade is calibrated on the full search's segments: the contour stage (h_contour.h)
  // would find the H first and leave them unmade, so a detector without it reads the frame.
  std::optional<HMarkerDetector> full_search;
  if (detector.params().contour.enabled) {
    DetectorParams p = detector.params();
    p.contour.enabled = false;
    full_search.emplace(detector.camera(), detector.model(), p);
  }
  HMarkerDetector& det = full_search ? *full_search : detector;
  const Detection& d = det.detect(grey, DetectPrior{});
  CalibrationFrame f;
  f.altitude_m = altitude_m;
  f.has_marker = outline_px != nullptr;
  if (outline_px) {
    f.outline_px = *outline_px;
  }
  f.width = grey.width;
  f.height = grey.height;
  f.grey.resize(static_cast<std::size_t>(grey.width) * grey.height);
  for (int y = 0; y < grey.height; ++y) {
    std::copy_n(grey.row(y), grey.width,
                f.grey.begin() + static_cast<std::ptrdiff_t>(y) * grey.width);
  }
  f.threshold = d.threshold;
  f.polarity = det.model().polarity;
  const auto& ideal = det.ideal_segments();
  const auto& features = det.feature_points();
  // The detector makes one feature point per ideal segment, in order (hmarker_detector.cpp).
  const std::size_t n = std::min(ideal.size(), features.size());
  f.points.assign(features.begin(), features.begin() + static_cast<std::ptrdiff_t>(n));
  f.on_h.assign(n, 0);
  if (outline_px) {
    for (std::size_t i = 0; i < n; ++i) {
      f.on_h[i] = segment_on_outline(ideal[i], *outline_px, tol_px) ? 1 : 0;
    }
  }
  return f;
}

CurveFit fit_cascade_curve(std::span<const double> h, std::span<const double> y) {
  check_inputs(h, y);
  const double h_min = *std::min_element(h.begin(), h.end());
  // b > −min h keeps the pole below the data; 0.75 of the way keeps the curve usable a little
  // below the lowest altitude too. Above ~30 m the form is a straight line over any envelope.
  const double b_lo = -0.75 * h_min, b_hi = 30.0;
  constexpr int kGrid = 4000;
  auto b_at = [&](int k) {
    const double u = double(k) / kGrid;
    return b_lo + (b_hi - b_lo) * u * u;  // denser near the pole, where the SSE changes fastest
  };
  int best_k = 0;
  double best_sse = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= kGrid; ++k) {
    const double sse = fit_for_b(h, y, b_at(k)).sse;
    if (sse < best_sse) {
      best_sse = sse;
      best_k = k;
    }
  }
  // Golden section between the neighbours of the best grid point.
  double lo = b_at(std::max(best_k - 1, 0)), hi = b_at(std::min(best_k + 1, kGrid));
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = fit_for_b(h, y, x1).sse, f2 = fit_for_b(h, y, x2).sse;
  for (int it = 0; it < 200 && hi - lo > 1e-13 * (1.0 + std::abs(lo)); ++it) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = fit_for_b(h, y, x1).sse;
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = fit_for_b(h, y, x2).sse;
    }
  }
  double b = f1 <= f2 ? x1 : x2;
  LinearFit best = fit_for_b(h, y, b);
  if (best_sse < best.sse) {  // the grid point itself (a boundary, or a flat SSE)
    b = b_at(best_k);
    best = fit_for_b(h, y, b);
  }
  CurveFit out;
  out.curve = {best.a, b, best.c};
  out.samples = static_cast<int>(h.size());
  out.rms = std::sqrt(best.sse / static_cast<double>(h.size()));
  return out;
}

CalibrationResult calibrate_cascade(std::span<const CalibrationFrame> frames,
                                    const CascadeParams& base, const CalibrationRules& rules) {
  CalibrationResult res;
  res.params = base;
  CascadeParams& p = res.params;
  int width = 0, height = 0;
  for (const CalibrationFrame& f : frames) {
    width = std::max(width, f.width);
    height = std::max(height, f.height);
  }
  // minPts: Lin et al.'s 7 needs at least 7 segments on the H. A small H (few pixels per
  // stroke) yields fewer, and then no cluster can ever hold it; so minPts drops to what the H
  // shows in all but (1 − coverage) of the frames, never below 2 (DBSCAN's least).
  {
    std::vector<double> counts;
    for (const CalibrationFrame& f : frames) {
      if (f.has_marker) {
        counts.push_back(f.h_points());
      }
    }
    const double low = quantile(counts, 1.0 - rules.coverage);
    if (!counts.empty() && low < base.min_pts) {
      p.min_pts = std::max(2, static_cast<int>(low));
    }
  }
  // The cascade object owns the DBSCAN (the same code the detector runs); large, so on the heap.
  auto cascade = std::make_unique<Cascade>(std::max(width, 1), std::max(height, 1), p);

  // Pass 1: per marker frame, the H's points and the eps that keeps them one cluster.
  std::vector<const CalibrationFrame*> used;
  for (const CalibrationFrame& f : frames) {
    if (!f.has_marker) {
      continue;
    }
    ++res.frames;
    FrameSample s;
    s.altitude_m = f.altitude_m;
    std::vector<FeaturePoint> hp;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      if (f.on_h[i]) {
        hp.push_back(f.points[i]);
      }
    }
    s.h_points = static_cast<int>(hp.size());
    auto one_cluster = [&](double eps) {
      if (cascade->dbscan(hp, eps) != 1) {
        return false;
      }
      const auto labels = cascade->labels();
      return std::all_of(labels.begin(), labels.end(), [](std::int32_t l) { return l == 0; });
    };
    if (s.h_points >= p.min_pts) {
      // At eps ≥ the points' diameter every point is core and they are one cluster.
      double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
      for (const FeaturePoint& q : hp) {
        x0 = std::min(x0, q.mid.x());
        y0 = std::min(y0, q.mid.y());
        x1 = std::max(x1, q.mid.x());
        y1 = std::max(y1, q.mid.y());
      }
      double lo = 1.0, hi = std::hypot(x1 - x0, y1 - y0) + 2.0;
      if (one_cluster(hi)) {
        s.usable = true;
        if (one_cluster(lo)) {
          hi = lo;
        }
        while (hi - lo > 0.05) {  // DBSCAN's clusters only merge as eps grows: bisection
          const double mid = 0.5 * (lo + hi);
          (one_cluster(mid) ? hi : lo) = mid;
        }
        s.eps_px = hi;
      }
    }
    res.samples.push_back(s);
    used.push_back(&f);
  }
  std::vector<double> hs, ys;
  std::vector<std::size_t> idx;  // usable samples
  for (std::size_t i = 0; i < res.samples.size(); ++i) {
    if (res.samples[i].usable) {
      idx.push_back(i);
    }
  }
  res.usable = static_cast<int>(idx.size());
  auto fit = [&](auto&& value) {
    hs.clear();
    ys.clear();
    for (std::size_t i : idx) {
      hs.push_back(res.samples[i].altitude_m);
      ys.push_back(value(res.samples[i]));
    }
    return fit_cascade_curve(hs, ys);
  };
  // The curve scaled to lie above the need in `coverage` of the samples, plus the margin.
  auto cover = [&](const CurveFit& cf, auto&& value, double& scale) {
    std::vector<double> ratio;
    for (std::size_t i : idx) {
      const double fv = cf.curve(res.samples[i].altitude_m);
      ratio.push_back(fv > 0 ? value(res.samples[i]) / fv : 1.0);
    }
    scale = rules.margin * quantile(ratio, rules.coverage);
    return CascadeCurve{cf.curve.a * scale, cf.curve.b, cf.curve.c * scale};
  };
  res.eps = fit([](const FrameSample& s) { return s.eps_px; });
  p.eps_px = cover(
      res.eps, [](const FrameSample& s) { return s.eps_px; }, res.eps_scale);

  // Pass 2: the cluster holding the H at the fitted eps; its count and the ROI side it needs.
  std::vector<Vec2> centres(res.samples.size(), Vec2::Zero());
  std::vector<std::int32_t> cluster_of(res.samples.size(), -1);
  std::vector<std::vector<std::int32_t>> labels_of(res.samples.size());
  for (std::size_t i : idx) {
    const CalibrationFrame& f = *used[i];
    FrameSample& s = res.samples[i];
    const std::size_t nc = cascade->dbscan(f.points, p.eps_px(f.altitude_m));
    const auto labels = cascade->labels();
    labels_of[i].assign(labels.begin(), labels.end());
    const std::int32_t c = h_cluster(labels, f.on_h, nc);
    cluster_of[i] = c;
    if (c < 0) {
      continue;  // counts as zero points, which the band then has to cover
    }
    Vec2 sum = Vec2::Zero();
    int h_in = 0;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      if (labels[k] == c) {
        ++s.cluster_points;
        sum += f.points[k].mid;
        h_in += f.on_h[k];
      }
    }
    s.h_in_cluster = double(h_in) / s.h_points;
    centres[i] = sum / s.cluster_points;
    Vec2 hc = Vec2::Zero();
    for (const Vec2& v : f.outline_px) {
      hc += v / 12.0;
    }
    const double cx = hc.x(), cy = hc.y();
    double half = 0;
    for (const Vec2& v : f.outline_px) {
      half = std::max({half, std::abs(v.x() - cx), std::abs(v.y() - cy)});
    }
    s.roi_px = 2 * half;
  }
  res.points = fit([](const FrameSample& s) { return double(s.cluster_points); });
  p.points = res.points.curve;
  {
    std::vector<double> r;
    r.reserve(idx.size());
    for (std::size_t i : idx) {
      r.push_back(std::abs(res.samples[i].cluster_points - p.points(res.samples[i].altitude_m)));
    }
    p.points_delta = std::ceil(rules.margin * quantile(r, rules.coverage));
  }
  res.roi = fit([](const FrameSample& s) { return s.roi_px; });
  p.roi_px = cover(
      res.roi, [](const FrameSample& s) { return s.roi_px; }, res.roi_scale);

  // Pass 3: the fitted ROI around each H cluster: white ratio and in-ROI share.
  std::vector<double> whites, shares;
  for (std::size_t i : idx) {
    FrameSample& s = res.samples[i];
    if (cluster_of[i] < 0) {
      continue;
    }
    const CalibrationFrame& f = *used[i];
    const PixelRect roi = cascade_roi(centres[i], std::max(16.0, p.roi_px(f.altitude_m)));
    s.white_ratio = std::max(0.0, white_ratio(f, roi, p.local_threshold));
    int inside = 0;
    for (std::size_t k = 0; k < labels_of[i].size(); ++k) {
      inside += labels_of[i][k] == cluster_of[i] &&
                roi.contains(f.points[k].mid.x(), f.points[k].mid.y());
    }
    s.in_roi_share = double(inside) / s.cluster_points;
    whites.push_back(s.white_ratio);
    shares.push_back(s.in_roi_share);
  }
  const double tail = 0.5 * (1.0 - rules.coverage);
  res.white_lo = quantile(whites, tail);
  res.white_hi = quantile(whites, 1.0 - tail);
  p.white_ratio = 0.5 * (res.white_lo + res.white_hi);
  p.white_delta = rules.margin * 0.5 * (res.white_hi - res.white_lo);
  res.in_roi_lo = quantile(shares, 1.0 - rules.coverage);
  p.in_roi_share = std::clamp(1.0 - rules.margin * (1.0 - res.in_roi_lo), 0.0, 1.0);

  // Hypotheses for a search without an altitude: six, geometrically spaced (equal ratios, so
  // the curves are equally far off between any two).
  const auto [lo_it, hi_it] = std::minmax_element(hs.begin(), hs.end());
  p.n_hypotheses = static_cast<int>(p.altitude_hypotheses_m.size());
  for (int k = 0; k < p.n_hypotheses; ++k) {
    p.altitude_hypotheses_m[static_cast<std::size_t>(k)] =
        *lo_it * std::pow(*hi_it / *lo_it, double(k) / (p.n_hypotheses - 1));
  }
  return res;
}

CascadeCheck check_cascade(const CascadeParams& params, std::span<const CalibrationFrame> frames) {
  CascadeCheck out;
  int width = 1, height = 1;
  for (const CalibrationFrame& f : frames) {
    width = std::max(width, f.width);
    height = std::max(height, f.height);
  }
  auto cascade = std::make_unique<Cascade>(width, height, params);
  BoundedVector<ClusterCandidate> cands(256);
  for (const CalibrationFrame& f : frames) {
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const Vec2& v : f.outline_px) {
      x0 = std::min(x0, v.x());
      y0 = std::min(y0, v.y());
      x1 = std::max(x1, v.x());
      y1 = std::max(y1, v.y());
    }
    auto on_h = [&](const ClusterCandidate& c) {
      return f.has_marker && c.centre.x() >= x0 && c.centre.x() <= x1 && c.centre.y() >= y0 &&
             c.centre.y() <= y1;
    };
    bool hit = false, hit_search = false;
    int false_known = 0, false_search = 0;
    cascade->run(f.points, f.view(), f.threshold, f.polarity, f.altitude_m, cands);
    for (const ClusterCandidate& c : cands) {
      hit |= on_h(c);
      false_known += on_h(c) ? 0 : 1;
    }
    cascade->run(f.points, f.view(), f.threshold, f.polarity, -1.0, cands);
    for (const ClusterCandidate& c : cands) {
      hit_search |= on_h(c);
      false_search += on_h(c) ? 0 : 1;
    }
    if (f.has_marker) {
      ++out.frames;
      out.passed += hit;
      out.passed_search += hit_search;
    } else {
      ++out.marker_free_frames;
      out.false_candidates += false_known;
      out.false_candidates_search += false_search;
    }
  }
  return out;
}

}  // namespace deckhand::hmarker
