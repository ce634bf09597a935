#pragma once
// Plane polygons for occluders: containment (even–odd rule, so any simple or self-crossing
// outline works) and the exact area of a union of polygons inside a set of axis-aligned
// rectangles, by scanlines. Reentrant; PolygonCoverage is thread-bound (reuses its buffers).
#include <span>
#include <vector>

#include "geometry/pose.h"

namespace deckhand::render {

// Even–odd containment of (x, y) in the closed outline v[0..n-1].
bool polygon_contains(std::span<const Vec2> v, double x, double y) noexcept;

struct AxisBox {
  double x0, x1, y0, y1;  // x in [x0, x1], y in [y0, y1]
};

class PolygonCoverage {
 public:
  // Exact area of (union of `polygons`) ∩ (union of `boxes`, which must not overlap). Between
  // consecutive "events" (vertex heights, box edges, heights where an edge crosses another edge
  // or a box side) the covered length of a horizontal line is linear in y, so one scanline at
  // each band's middle integrates it exactly. Allocates only when a scene has more edges or
  // crossings than any before.
  double covered_area(std::span<const std::vector<Vec2>> polygons, std::span<const AxisBox> boxes);

 private:
  struct Interval {
    double a, b;
  };
  double covered_length(std::span<const std::vector<Vec2>> polygons, std::span<const AxisBox> boxes,
                        double y);
  std::vector<double> events_;
  std::vector<double> crossings_;
  std::vector<Interval> intervals_;
};

}  // namespace deckhand::render
