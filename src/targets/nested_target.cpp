#include "targets/nested_target.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace deckhand {

Vec2 det_cos_sin_deg(double deg) noexcept {
  // Reduce to r in [−45°, 45°] and a quadrant q, then Taylor series in radians (|x| ≤ π/4: 12
  // terms are below an ulp).
  double q = std::floor(deg / 90.0 + 0.5);
  double r = deg - 90.0 * q;
  const double x = r * (3.14159265358979323846 / 180.0);
  double c = 1.0, s = x;
  {
    double term_c = 1.0, term_s = x;
    const double x2 = x * x;
    for (int k = 1; k <= 12; ++k) {
      term_c *= -x2 / ((2.0 * k - 1.0) * (2.0 * k));
      term_s *= -x2 / ((2.0 * k) * (2.0 * k + 1.0));
      c += term_c;
      s += term_s;
    }
  }
  if (r == 0.0) {
    c = 1.0;
    s = 0.0;
  }
  long long quadrant = static_cast<long long>(q) % 4;
  if (quadrant < 0) {
    quadrant += 4;
  }
  switch (quadrant) {
    case 1: return {-s, c};
    case 2: return {-c, -s};
    case 3: return {s, -c};
    default: return {c, s};
  }
}

Pose inner_frame_pose(const Vec2& offset_m, double yaw_deg) noexcept {
  const Vec2 cs = det_cos_sin_deg(yaw_deg);
  Pose p;
  p.R << cs.x(), -cs.y(), 0.0, cs.y(), cs.x(), 0.0, 0.0, 0.0, 1.0;
  p.p = Vec3(offset_m.x(), offset_m.y(), 0.0);
  return p;
}

Vec2 inner_to_target(const InnerMarker& inner, const Vec2& p_I) noexcept {
  const Vec3 p = inner.target_from_inner.apply(Vec3(p_I.x(), p_I.y(), 0.0));
  return {p.x(), p.y()};
}

namespace {

struct Box {
  double x0, x1, y0, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool inside(const Box& o) const { return x0 >= o.x0 && x1 <= o.x1 && y0 >= o.y0 && y1 <= o.y1; }
};

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", 1000.0 * m);
  return b;
}

// Axis-aligned box in T of the inner-frame rectangle |x| <= hx, |y| <= hy.
Box box_in_target(const InnerMarker& in, double hx, double hy) {
  Box b{1e9, -1e9, 1e9, -1e9};
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const Vec2 p = inner_to_target(in, Vec2(sx * hx, sy * hy));
      b.x0 = std::min(b.x0, p.x());
      b.x1 = std::max(b.x1, p.x());
      b.y0 = std::min(b.y0, p.y());
      b.y1 = std::max(b.y1, p.y());
    }
  }
  return b;
}

void check_moire(TableReader& t, const MoireTarget& outer, const InnerMarker& in) {
  const auto& m = std::get<MoireTarget>(in.target);
  const double half = 0.5 * m.board_size_m;
  // The inner cell's own features lie on its square.
  for (const MoireLight& l : m.lights) {
    if (std::max(std::fabs(l.position_m.x()), std::fabs(l.position_m.y())) + l.radius_m > half) {
      t.fail("lights", std::string("inner light ") + l.id + " is outside the inner board (" +
                           mm(m.board_size_m) + " square)");
    }
  }
  for (const MoireWindow& w : m.windows) {
    if (std::max({std::fabs(w.min_m.x()), std::fabs(w.max_m.x()), std::fabs(w.min_m.y()),
                  std::fabs(w.max_m.y())}) > half) {
      t.fail("windows", "inner window " + w.name + " is outside the inner board (" +
                            mm(m.board_size_m) + " square)");
    }
  }
  // The square sits in the outer board's opaque centre, clear of its windows and lights.
  const Box cell = box_in_target(in, half, half);
  const double oh = 0.5 * outer.board_size_m;
  if (!cell.inside(Box{-oh, oh, -oh, oh})) {
    t.fail("board_size_m", "the inner board does not fit on the outer board");
  }
  for (const MoireWindow& w : outer.windows) {
    if (cell.overlaps(Box{w.min_m.x(), w.max_m.x(), w.min_m.y(), w.max_m.y()})) {
      t.fail("board_size_m", "the inner board (" + mm(m.board_size_m) +
                                 " square) overlaps the outer window " + w.name +
                                 ": it must lie in the outer board's opaque centre");
    }
  }
  for (const MoireLight& l : outer.lights) {
    const Vec2& c = l.position_m;
    if (cell.overlaps(
            Box{c.x() - l.radius_m, c.x() + l.radius_m, c.y() - l.radius_m, c.y() + l.radius_m})) {
      t.fail("board_size_m", std::string("the inner board overlaps the outer light ") + l.id);
    }
  }
  if (m.light_colour == outer.light_colour) {
    t.fail("light_colour",
           "the inner cell's lights need the other colour than the outer's (the outer's "
           "light detector would take them for its own, and the reverse)");
  }
}

void check_h(TableReader& t, const HMarkerTarget& outer, const InnerMarker& in) {
  const auto& h = std::get<HMarkerTarget>(in.target);
  if (h.polarity == outer.polarity) {
    t.fail("polarity",
           "the inner H is painted on the outer H's paint, so it needs the opposite polarity");
  }
  if (h.ring_width_m > 0 || h.ring_outer_radius_m > 0) {
    t.fail("ring_outer_radius_m", "an inner H has no ring (set ring_outer_radius_m = 0)");
  }
  // |x| <= crossbar/2, |y| <= width/2 is paint everywhere (crossbar plus the uprights' strip).
  const Box paint{-0.5 * outer.crossbar_height_m, 0.5 * outer.crossbar_height_m,
                  -0.5 * outer.width_m, 0.5 * outer.width_m};
  const Box inner = box_in_target(in, 0.5 * h.length_m, 0.5 * h.width_m);
  if (!inner.inside(paint)) {
    t.fail("length_m", "the inner H (" + mm(h.length_m) + " x " + mm(h.width_m) +
                           ") does not lie on the outer H's paint (|x| <= " +
                           mm(0.5 * outer.crossbar_height_m) +
                           ", |y| <= " + mm(0.5 * outer.width_m) + " in T)");
  }
}

}  // namespace

InnerMarker read_inner_marker(TableReader& t, const TargetDefinition& outer) {
  InnerMarker in;
  const auto off = t.numbers("offset_m", 2, 2, -10.0, 10.0);
  in.offset_m = Vec2(off[0], off[1]);
  const double yaw_deg = t.number_or("yaw_deg", 0.0, -360.0, 360.0);
  in.yaw_rad = yaw_deg * (3.14159265358979323846 / 180.0);
  in.target_from_inner = inner_frame_pose(in.offset_m, yaw_deg);
  if (const auto* m = std::get_if<MoireTarget>(&outer)) {
    in.target = read_moire_target(t);
    t.finish();
    check_moire(t, *m, in);
  } else {
    in.target = read_h_marker_target(t);
    t.finish();
    check_h(t, std::get<HMarkerTarget>(outer), in);
  }
  return in;
}

}  // namespace deckhand
