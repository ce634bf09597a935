#include "vision/hmarker/h_model.h"

#include <cmath>

namespace deckhand::hmarker {

HModel HModel::from_target(const HMarkerTarget& t) {
  HModel m;
  m.vertex = t.vertices();
  const double L = t.length_m / 2, W = t.width_m / 2, I = W - t.stroke_m,
               C = t.crossbar_height_m / 2;
  m.y_lines = {-W, -I, I, W};
  m.x_lines = {-L, -C, C, L};
  m.length_m = t.length_m;
  m.width_m = t.width_m;
  m.stroke_m = t.stroke_m;
  m.crossbar_m = t.crossbar_height_m;
  m.polarity = t.polarity;
  if (t.ring_outer_radius_m > 0 && t.ring_width_m > 0) {
    m.ring_outer_m = t.ring_outer_radius_m;
    m.ring_inner_m = t.ring_outer_radius_m - t.ring_width_m;
  }
  auto index_of = [](const std::array<double, 4>& lines, double v) {
    int best = 0;
    for (int i = 1; i < 4; ++i) {
      if (std::abs(lines[static_cast<std::size_t>(i)] - v) <
          std::abs(lines[static_cast<std::size_t>(best)] - v)) {
        best = i;
      }
    }
    return best;
  };
  // Signed area fixes the walking direction, hence which side of each edge is outside.
  double area2 = 0;
  for (int i = 0; i < 12; ++i) {
    const Vec2& a = m.vertex[static_cast<std::size_t>(i)];
    const Vec2& b = m.vertex[static_cast<std::size_t>((i + 1) % 12)];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  m.paint_area_m2 = std::abs(area2) / 2;
  for (int i = 0; i < 12; ++i) {
    HEdge& e = m.edge[static_cast<std::size_t>(i)];
    e.a = i;
    e.b = (i + 1) % 12;
    const Vec2& a = m.vertex[static_cast<std::size_t>(e.a)];
    const Vec2& b = m.vertex[static_cast<std::size_t>(e.b)];
    e.along_x = std::abs(a.y() - b.y()) < 1e-12;
    e.line = e.along_x ? index_of(m.y_lines, a.y()) : index_of(m.x_lines, a.x());
    const Vec2 d = (b - a).normalized();
    // Counter-clockwise (positive area) polygons have their outside on the right of each edge.
    e.outward = area2 > 0 ? Vec2(d.y(), -d.x()) : Vec2(-d.y(), d.x());
    e.length_m = (b - a).norm();
  }
  for (int i = 0; i < 12; ++i) {
    const Vec2& v = m.vertex[static_cast<std::size_t>(i)];
    m.vertex_lines[static_cast<std::size_t>(i)] = {index_of(m.x_lines, v.x()),
                                                   index_of(m.y_lines, v.y())};
  }
  return m;
}

bool HModel::inside_paint(const Vec2& p) const noexcept {
  const double L = x_lines[3], C = x_lines[2], W = y_lines[3], I = y_lines[2];
  const double ay = std::abs(p.y());
  if (std::abs(p.x()) <= L && ay >= I && ay <= W) {
    return true;
  }
  return std::abs(p.x()) <= C && ay <= I;
}

bool HModel::inside_ring(const Vec2& p) const noexcept {
  if (!has_ring()) {
    return false;
  }
  const double r2 = p.squaredNorm();
  return r2 <= ring_outer_m * ring_outer_m && r2 >= ring_inner_m * ring_inner_m;
}

std::array<double, 4> HModel::y_pattern() const noexcept {
  std::array<double, 4> p{};
  for (int i = 0; i < 4; ++i) {
    p[static_cast<std::size_t>(i)] =
        (y_lines[static_cast<std::size_t>(i)] - y_lines[0]) / (y_lines[3] - y_lines[0]);
  }
  return p;
}

std::array<double, 4> HModel::x_pattern() const noexcept {
  std::array<double, 4> p{};
  for (int i = 0; i < 4; ++i) {
    p[static_cast<std::size_t>(i)] =
        (x_lines[static_cast<std::size_t>(i)] - x_lines[0]) / (x_lines[3] - x_lines[0]);
  }
  return p;
}

Vec3 HModel::plane_line(bool along_x, int i) const noexcept {
  // along_x: y = y_i  →  0·x + 1·y − y_i = 0;  else x = x_i.
  return along_x ? Vec3(0, 1, -y_lines[static_cast<std::size_t>(i)])
                 : Vec3(1, 0, -x_lines[static_cast<std::size_t>(i)]);
}

}  // namespace deckhand::hmarker
