#include "artwork/artwork.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "artwork/svg_writer.h"

namespace deckhand::artwork {

using namespace detail;

std::string mt1_ruling_svg(const MoireTarget& t, RulingLayer layer) {
  const double board_mm = 1000.0 * t.board_size_m;
  const double size = board_mm + 2 * kMargin;
  // Both rulings lie with their toner against the acrylic (at z = 0 and z = d exactly, SPEC §3):
  // the top sheet face down, so it is printed mirrored; the bottom sheet face up.
  const Page p{0.5 * board_mm, kMargin, layer == RulingLayer::kTop};
  const std::string which = layer == RulingLayer::kTop ? "top" : "bottom";
  Svg svg(size, size + 36, t.name + " " + which + " ruling, 1:1");
  svg.rect(p.margin, p.margin, board_mm, board_mm, "board",
           "fill:none;stroke:#000;stroke-width:0.1");
  for (const MoireWindow& w : t.windows) {
    window_bars(svg, p, w, "");
  }
  // Legend under the board (nothing is printed inside the windows but the bars).
  double ly = p.margin + board_mm + 5;
  for (const MoireWindow& w : t.windows) {
    svg.text(p.margin, ly, 3,
             w.name + ": lambda " + label(1000.0 * w.wavelength_m) + " mm, bars across " +
                 (w.axis == MoireAxis::kX ? "x" : "y") + ", first bar edge at s0 + lambda/4 (s0 " +
                 label(1000.0 * w.start_m) + " mm)");
    ly += 4;
  }
  for (const MoireLight& l : t.lights) {
    light_mark(svg, p, l, "");
  }
  // Registration crosshairs 10 mm outside each board corner, on both sheets alike.
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const double cx = p.margin + p.half_mm + sx * (p.half_mm + 10);
      const double cy = p.margin + p.half_mm + sy * (p.half_mm + 10);
      crosshair(svg, cx, cy, 5, "registration");
      svg.circle(cx, cy, 2.5, "registration", "fill:none;stroke:#000;stroke-width:0.15");
    }
  }
  svg.text(p.margin, 8, 4,
           t.name + " " + which + " ruling (" +
               (layer == RulingLayer::kTop
                    ? "on the acrylic's top face): printed MIRRORED, lay it toner side DOWN"
                    : "under the acrylic): lay it toner side UP") +
               ", against the acrylic; 100 % scale, front edge up");
  svg.scale_bar(0.5 * size - 50, size + 24);
  return svg.finish();
}

std::string mt1_assembly_svg(const MoireTarget& t) {
  const double board_mm = 1000.0 * t.board_size_m;
  const double width = board_mm + 2 * kMargin + 240, height = board_mm + 2 * kMargin + 40;
  const Page p{0.5 * board_mm, kMargin};
  Svg svg(width, height, t.name + " drilling and assembly drawing, 1:1");
  svg.rect(p.margin, p.margin, board_mm, board_mm, "board",
           "fill:none;stroke:#000;stroke-width:0.3");
  for (const MoireWindow& w : t.windows) {
    const double x0 = p.px(w.min_m.y()), y0 = p.py(w.max_m.x());
    svg.rect(x0, y0, 1000.0 * (w.max_m.y() - w.min_m.y()), 1000.0 * (w.max_m.x() - w.min_m.x()),
             "window", "fill:#ddd;stroke:#000;stroke-width:0.2", " data-window=\"" + w.name + "\"");
    svg.text(x0 + 1, y0 + 4, 3, w.name);
  }
  double ty = p.margin + 4;
  const double tx = p.margin + board_mm + 15;
  svg.text(tx, ty, 4.5, t.name + ": drilling and assembly (dimensions in mm)");
  ty += 8;
  svg.text(tx, ty, 3.5,
           "Board " + label(board_mm) + " x " + label(board_mm) +
               ", origin at the centre, x to the front edge (up), y right");
  ty += 7;
  for (const MoireLight& l : t.lights) {
    const double cx = p.px(l.position_m.y()), cy = p.py(l.position_m.x());
    svg.circle(cx, cy, 1000.0 * l.radius_m, "light", "fill:#c00;stroke:#000;stroke-width:0.2",
               std::string(" data-light=\"") + l.id + "\"");
    crosshair(svg, cx, cy, 1000.0 * l.radius_m + 3, "light-mark");
    svg.text(tx, ty, 3.5,
             std::string("Light ") + l.id + ": hole d " + label(2000.0 * l.radius_m) + " at x " +
                 label(1000.0 * l.position_m.x()) + ", y " + label(1000.0 * l.position_m.y()) +
                 (l.id == 'A' ? " (orientation light)" : ""));
    ty += 5.5;
  }
  ty += 3;
  for (const MoireWindow& w : t.windows) {
    svg.text(tx, ty, 3.5,
             "Window " + w.name + ": x " + label(1000.0 * w.min_m.x()) + ".." +
                 label(1000.0 * w.max_m.x()) + ", y " + label(1000.0 * w.min_m.y()) + ".." +
                 label(1000.0 * w.max_m.y()) + ", lambda " + label(1000.0 * w.wavelength_m));
    ty += 5.5;
  }
  // Section through the layers (4:1 vertically so the 12 mm gap reads).
  ty += 8;
  svg.text(tx, ty, 3.5, "Section (vertical scale 4:1):");
  ty += 4;
  const double sx = tx, sw = 140, gap_mm = 1000.0 * t.gap_m, k = 4.0;
  svg.rect(sx, ty, sw, 0.6 * k, "layer-top-ruling", "fill:#000");
  svg.text(sx + sw + 3, ty + 2, 3, "top ruling (z = 0), toner side down (printed mirrored)");
  svg.rect(sx, ty + 0.6 * k, sw, gap_mm * k, "layer-gap", "fill:#cde;stroke:#000;stroke-width:0.2",
           " data-gap-mm=\"" + num(gap_mm) + "\"");
  svg.text(sx + sw + 3, ty + 0.6 * k + gap_mm * k / 2, 3,
           "acrylic, n = " + num(t.refractive_index) + ", d = " + label(gap_mm) + " mm");
  const double yb = ty + 0.6 * k + gap_mm * k;
  svg.rect(sx, yb, sw, 0.6 * k, "layer-bottom-ruling", "fill:#000");
  svg.text(sx + sw + 3, yb + 2, 3, "bottom ruling (z = d), toner side up, shifted by delta");
  svg.rect(sx, yb + 0.6 * k + 2, sw, 3 * k, "layer-diffuser",
           "fill:#eee;stroke:#000;stroke-width:0.2");
  svg.text(sx + sw + 3, yb + 0.6 * k + 2 + 1.5 * k, 3, "diffuser + uniform white backlight");
  ty = yb + 0.6 * k + 2 + 3 * k + 10;
  svg.text(tx, ty, 3.2, "Lights: red LEDs behind 10 mm diffusers, flush with the top face.");
  ty += 5;
  svg.text(tx, ty, 3.2, "Measure delta once built (docs/building-a-target.md) and write it");
  ty += 4.5;
  svg.text(tx, ty, 3.2, "as misalignment_m in the target file.");
  svg.scale_bar(p.margin, height - 12);
  return svg.finish();
}

std::string h_marker_svg(const HMarkerTarget& target, double scale) {
  const HMarkerTarget& h = target;
  const double s = 1000.0 * scale;  // m → mm at this scale
  const double r_out = std::max(h.ring_outer_radius_m, 0.5 * std::hypot(h.length_m, h.width_m));
  const double half = r_out * s + 10.0;
  const double margin = 20.0;
  const double size = 2 * (half + margin);
  const double c = margin + half;  // page centre
  const bool light_marker = h.polarity == MarkerPolarity::kLightOnDark;
  const std::string marker_fill = light_marker ? "#fff" : "#000";
  const std::string deck_fill = light_marker ? "#000" : "#fff";
  Svg svg(size, size + 24, h.name + " at scale " + num(scale));
  svg.rect(margin, margin, 2 * half, 2 * half, "deck", "fill:" + deck_fill);
  // The H: one polygon through HMarkerTarget::vertices(), front edge (+x) up.
  std::string pts;
  for (const Vec2& v : h.vertices()) {
    pts += num(c + s * v.y()) + "," + num(c - s * v.x()) + " ";
  }
  pts.pop_back();
  svg.polygon(pts, "h", "fill:" + marker_fill);
  // Its three rectangles as well (for measuring tools; invisible).
  const double L = 0.5 * h.length_m, W = 0.5 * h.width_m, I = W - h.stroke_m;
  const double C = 0.5 * h.crossbar_height_m;
  svg.rect(c - s * W, c - s * L, s * h.stroke_m, s * h.length_m, "h-upright", "fill:none");
  svg.rect(c + s * I, c - s * L, s * h.stroke_m, s * h.length_m, "h-upright", "fill:none");
  svg.rect(c - s * I, c - s * C, 2 * s * I, s * h.crossbar_height_m, "h-crossbar", "fill:none");
  if (h.ring_width_m > 0) {
    const double r_mid = (h.ring_outer_radius_m - 0.5 * h.ring_width_m) * s;
    svg.circle(c, c, r_mid, "ring",
               "fill:none;stroke:" + marker_fill + ";stroke-width:" + num(s * h.ring_width_m),
               " data-outer-radius-mm=\"" + num(s * h.ring_outer_radius_m) + "\"");
  }
  // Front-edge arrow and dimensions outside the deck.
  svg.text(c, margin - 6, 4, "front (+x)", "middle");
  svg.text(margin, size + 2, 3.5,
           h.name + " at " + num(scale) + " x: H " + label(s * h.length_m) + " x " +
               label(s * h.width_m) + " mm, stroke " + label(s * h.stroke_m) + ", crossbar " +
               label(s * h.crossbar_height_m) + ", ring outer radius " +
               label(s * h.ring_outer_radius_m) + " width " + label(s * h.ring_width_m));
  svg.scale_bar(margin, size + 12);
  return svg.finish();
}

}  // namespace deckhand::artwork
