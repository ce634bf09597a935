#include "render/polygon.h"

#include <algorithm>

namespace deckhand::render {

bool polygon_contains(std::span<const Vec2> v, double x, double y) noexcept {
  bool inside = false;
  const std::size_t n = v.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double yi = v[i].y(), yj = v[j].y();
    if ((yi > y) != (yj > y)) {
      const double xc = v[j].x() + (y - yj) * (v[i].x() - v[j].x()) / (yi - yj);
      if (x < xc) {
        inside = !inside;
      }
    }
  }
  return inside;
}

double PolygonCoverage::covered_length(std::span<const std::vector<Vec2>> polygons,
                                       std::span<const AxisBox> boxes, double y) {
  // Intervals of x covered by each polygon on this line (even–odd pairs), then their union
  // clipped to each box.
  intervals_.clear();
  for (const auto& poly : polygons) {
    crossings_.clear();
    const std::size_t n = poly.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const double yi = poly[i].y(), yj = poly[j].y();
      if ((yi > y) != (yj > y)) {
        crossings_.push_back(poly[j].x() + (y - yj) * (poly[i].x() - poly[j].x()) / (yi - yj));
      }
    }
    std::sort(crossings_.begin(), crossings_.end());
    for (std::size_t k = 0; k + 1 < crossings_.size(); k += 2) {
      intervals_.push_back({crossings_[k], crossings_[k + 1]});
    }
  }
  if (intervals_.empty()) {
    return 0.0;
  }
  std::sort(intervals_.begin(), intervals_.end(),
            [](const Interval& p, const Interval& q) { return p.a < q.a; });
  double total = 0.0;
  for (const AxisBox& b : boxes) {
    if (y < b.y0 || y >= b.y1) {  // half-open: adjacent boxes share no line
      continue;
    }
    double run_a = 0.0, run_b = 0.0;
    bool open = false;
    for (const Interval& iv : intervals_) {
      const double a = std::max(iv.a, b.x0), c = std::min(iv.b, b.x1);
      if (c <= a) {
        continue;
      }
      if (open && a <= run_b) {
        run_b = std::max(run_b, c);
      } else {
        if (open) {
          total += run_b - run_a;
        }
        run_a = a;
        run_b = c;
        open = true;
      }
    }
    if (open) {
      total += run_b - run_a;
    }
  }
  return total;
}

double PolygonCoverage::covered_area(std::span<const std::vector<Vec2>> polygons,
                                     std::span<const AxisBox> boxes) {
  if (polygons.empty() || boxes.empty()) {
    return 0.0;
  }
  double y_lo = boxes[0].y0, y_hi = boxes[0].y1;
  events_.clear();
  for (const AxisBox& b : boxes) {
    y_lo = std::min(y_lo, b.y0);
    y_hi = std::max(y_hi, b.y1);
    events_.push_back(b.y0);
    events_.push_back(b.y1);
  }
  const auto edge = [&](std::size_t p, std::size_t i, Vec2& a, Vec2& c) {
    const auto& poly = polygons[p];
    a = poly[i];
    c = poly[(i + 1) % poly.size()];
  };
  for (std::size_t p = 0; p < polygons.size(); ++p) {
    for (std::size_t i = 0; i < polygons[p].size(); ++i) {
      Vec2 a, c;
      edge(p, i, a, c);
      events_.push_back(a.y());
      // Crossings with the boxes' vertical sides.
      for (const AxisBox& b : boxes) {
        for (double x : {b.x0, b.x1}) {
          if ((a.x() - x) * (c.x() - x) < 0) {
            events_.push_back(a.y() + (x - a.x()) * (c.y() - a.y()) / (c.x() - a.x()));
          }
        }
      }
      // Crossings with every later edge (of any polygon).
      for (std::size_t q = p; q < polygons.size(); ++q) {
        for (std::size_t k = q == p ? i + 1 : 0; k < polygons[q].size(); ++k) {
          Vec2 e, f;
          edge(q, k, e, f);
          const double d1x = c.x() - a.x(), d1y = c.y() - a.y();
          const double d2x = f.x() - e.x(), d2y = f.y() - e.y();
          const double den = d1x * d2y - d1y * d2x;
          if (den == 0) {
            continue;
          }
          const double t = ((e.x() - a.x()) * d2y - (e.y() - a.y()) * d2x) / den;
          const double u = ((e.x() - a.x()) * d1y - (e.y() - a.y()) * d1x) / den;
          if (t > 0 && t < 1 && u > 0 && u < 1) {
            events_.push_back(a.y() + t * d1y);
          }
        }
      }
    }
  }
  std::sort(events_.begin(), events_.end());
  double area = 0.0;
  double prev = y_lo;
  for (std::size_t k = 0; k <= events_.size(); ++k) {
    const double next = k < events_.size() ? std::clamp(events_[k], y_lo, y_hi) : y_hi;
    if (next > prev) {
      area += covered_length(polygons, boxes, 0.5 * (prev + next)) * (next - prev);
      prev = next;
    }
  }
  return area;
}

}  // namespace deckhand::render
