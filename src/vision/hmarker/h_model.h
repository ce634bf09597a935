#pragma once
// The marker's geometry as the detector uses it, derived from a target file (HMarkerTarget):
// the 12 outline vertices in walking order (vertex map of Lin et al., Fig. 9), the 8 lines the
// outline lies on — four along x_T at y ∈ {−W, −I, +I, +W} and four along y_T at
// x ∈ {−L, −C, +C, +L} — the 12 edges with the line each lies on and its outward normal, and the
// ring's two edge circles. The H is symmetric under a half turn about z_T: vertex i and vertex
// i + 6 swap, which is why yaw is only known modulo 180° (SPEC §4).
//
// Value type; reentrant.
#include <array>

#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::hmarker {

struct HEdge {
  int a = 0, b = 0;             // vertex indices (a → b in walking order)
  bool along_x = true;          // lies on a line of constant y
  int line = 0;                 // index into y_lines (along_x) or x_lines
  Vec2 outward = Vec2::Zero();  // unit normal in T pointing out of the paint
  double length_m = 0;
};

struct HModel {
  std::array<Vec2, 12> vertex{};
  std::array<double, 4> y_lines{};  // ascending: −W, −I, +I, +W
  std::array<double, 4> x_lines{};  // ascending: −L, −C, +C, +L
  std::array<HEdge, 12> edge{};
  std::array<std::array<int, 2>, 12> vertex_lines{};  // {x_lines index, y_lines index}
  double length_m = 0, width_m = 0, stroke_m = 0, crossbar_m = 0;
  double ring_outer_m = 0, ring_inner_m = 0;
  MarkerPolarity polarity = MarkerPolarity::kLightOnDark;
  double paint_area_m2 = 0;

  bool has_ring() const noexcept { return ring_outer_m > 0 && ring_outer_m > ring_inner_m; }
  // Light-side sign: +1 when the paint is brighter than the deck.
  double paint_sign() const noexcept {
    return polarity == MarkerPolarity::kLightOnDark ? 1.0 : -1.0;
  }
  bool inside_paint(const Vec2& p) const noexcept;  // the H only (not the ring)
  bool inside_ring(const Vec2& p) const noexcept;
  // Normalised positions of the four lines of each family within their span (0 … 1).
  std::array<double, 4> y_pattern() const noexcept;
  std::array<double, 4> x_pattern() const noexcept;
  // Plane line (a, b, c): a·x + b·y + c = 0 for line `i` of a family.
  Vec3 plane_line(bool along_x, int i) const noexcept;

  static HModel from_target(const HMarkerTarget& t);
};

}  // namespace deckhand::hmarker
