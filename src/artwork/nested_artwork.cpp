#include "artwork/nested_artwork.h"

#include <cstdio>
#include <stdexcept>

#include "artwork/svg_writer.h"
#include "targets/nested_target.h"

namespace deckhand::artwork {

using namespace detail;

namespace {

// The SVG transform that puts inner-frame coordinates (drawn through the same Page as T) where
// the inner frame lies: a turn by its yaw about the page's origin of T, then its offset. On the
// page (+y_T right, +x_T up, y down) a turn from x_T toward y_T is clockwise: SVG's rotate(+a).
std::string inner_transform(const Page& p, const InnerMarker& in) {
  const double cx = p.margin + p.half_mm, cy = p.margin + p.half_mm;
  const double deg = in.yaw_rad * (180.0 / 3.14159265358979323846);
  return "translate(" + num(1000.0 * in.offset_m.y()) + " " + num(-1000.0 * in.offset_m.x()) +
         ") rotate(" + num(deg) + " " + num(cx) + " " + num(cy) + ")";
}

void registration(Svg& svg, const Page& p) {
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const double cx = p.margin + p.half_mm + sx * (p.half_mm + 10);
      const double cy = p.margin + p.half_mm + sy * (p.half_mm + 10);
      crosshair(svg, cx, cy, 5, "registration");
      svg.circle(cx, cy, 2.5, "registration", "fill:none;stroke:#000;stroke-width:0.15");
    }
  }
}

std::string colour_name(LightColour c) {
  return c == LightColour::kBlue ? "blue" : "red";
}

}  // namespace

std::string nested_ruling_svg(const MoireTarget& outer, const InnerMarker& in, NestedLayer layer) {
  if (layer == NestedLayer::kOuterBottom) {
    return mt1_ruling_svg(outer, RulingLayer::kBottom);
  }
  const MoireTarget& m = std::get<MoireTarget>(in.target);
  const double board_mm = 1000.0 * outer.board_size_m;
  const double size = board_mm + 2 * kMargin;
  const bool top = layer == NestedLayer::kTop;
  // The top sheet lies toner side down against the acrylic (artwork.cpp): printed mirrored.
  const Page p{0.5 * board_mm, kMargin, top};
  const std::string what = top ? "top ruling (MT-1 and inner cell)" : "inner cell bottom ruling";
  Svg svg(size, size + 56, outer.name + " " + what + ", 1:1");
  svg.rect(p.margin, p.margin, board_mm, board_mm, "board",
           "fill:none;stroke:#000;stroke-width:0.1");
  if (top) {
    for (const MoireWindow& w : outer.windows) {
      window_bars(svg, p, w, "");
    }
    for (const MoireLight& l : outer.lights) {
      light_mark(svg, p, l, "");
    }
  }
  svg.raw("<g class=\"inner-cell\" transform=\"" + inner_transform(p, in) + "\">\n");
  const double ih = 500.0 * m.board_size_m;
  svg.rect(p.margin + p.half_mm - ih, p.margin + p.half_mm - ih, 2 * ih, 2 * ih, "inner-board",
           "fill:none;stroke:#000;stroke-width:0.1;stroke-dasharray:1,1");
  for (const MoireWindow& w : m.windows) {
    window_bars(svg, p, w, "inner-");
  }
  for (const MoireLight& l : m.lights) {
    light_mark(svg, p, l, "inner-");
  }
  svg.raw("</g>\n");
  double ly = p.margin + board_mm + 5;
  if (top) {
    for (const MoireWindow& w : outer.windows) {
      svg.text(p.margin, ly, 3,
               w.name + ": lambda " + label(1000.0 * w.wavelength_m) + " mm, bars across " +
                   (w.axis == MoireAxis::kX ? "x" : "y"));
      ly += 4;
    }
  }
  for (const MoireWindow& w : m.windows) {
    svg.text(p.margin, ly, 3,
             "inner " + w.name + ": lambda " + label(1000.0 * w.wavelength_m) +
                 " mm, bars across " + (w.axis == MoireAxis::kX ? "x" : "y") +
                 ", first bar edge at s0 + lambda/4 (s0 " + label(1000.0 * w.start_m) + " mm)");
    ly += 4;
  }
  registration(svg, p);
  svg.text(p.margin, 8, 4,
           outer.name + " " + what +
               (top ? " on the acrylic's top face: printed MIRRORED, lay it toner side DOWN"
                    : ", laminated " + label(1000.0 * m.gap_m) +
                          " mm below the top face: lay it toner side UP") +
               ", against the acrylic; 100 % scale, front edge up");
  svg.scale_bar(0.5 * size - 50, size + 44);
  return svg.finish();
}

std::string nested_assembly_svg(const MoireTarget& outer, const InnerMarker& in) {
  const MoireTarget& m = std::get<MoireTarget>(in.target);
  const double board_mm = 1000.0 * outer.board_size_m;
  const double width = board_mm + 2 * kMargin + 260, height = board_mm + 2 * kMargin + 120;
  const Page p{0.5 * board_mm, kMargin};
  Svg svg(width, height, outer.name + " drilling and assembly drawing, 1:1");
  svg.rect(p.margin, p.margin, board_mm, board_mm, "board",
           "fill:none;stroke:#000;stroke-width:0.3");
  auto windows = [&](const MoireTarget& t, const std::string& prefix) {
    for (const MoireWindow& w : t.windows) {
      const double x0 = p.px(w.min_m.y()), y0 = p.py(w.max_m.x());
      svg.rect(x0, y0, 1000.0 * (w.max_m.y() - w.min_m.y()), 1000.0 * (w.max_m.x() - w.min_m.x()),
               prefix + "window", "fill:#ddd;stroke:#000;stroke-width:0.2",
               " data-window=\"" + w.name + "\"");
      svg.text(x0 + 1, y0 + 4, prefix.empty() ? 3 : 2.2, w.name);
    }
  };
  auto lights = [&](const MoireTarget& t, const std::string& prefix, const std::string& fill) {
    for (const MoireLight& l : t.lights) {
      const double cx = p.px(l.position_m.y()), cy = p.py(l.position_m.x());
      svg.circle(cx, cy, 1000.0 * l.radius_m, prefix + "light",
                 "fill:" + fill + ";stroke:#000;stroke-width:0.2",
                 std::string(" data-light=\"") + l.id + "\"");
    }
  };
  windows(outer, "");
  lights(outer, "", "#c00");
  svg.raw("<g class=\"inner-cell\" transform=\"" + inner_transform(p, in) + "\">\n");
  const double ih = 500.0 * m.board_size_m;
  svg.rect(p.margin + p.half_mm - ih, p.margin + p.half_mm - ih, 2 * ih, 2 * ih, "inner-board",
           "fill:none;stroke:#000;stroke-width:0.2;stroke-dasharray:2,1");
  windows(m, "inner-");
  lights(m, "inner-", m.light_colour == LightColour::kBlue ? "#00c" : "#c00");
  svg.raw("</g>\n");
  double ty = p.margin + 4;
  const double tx = p.margin + board_mm + 15;
  svg.text(tx, ty, 4.5, outer.name + ": drilling and assembly (dimensions in mm)");
  ty += 8;
  svg.text(tx, ty, 3.5,
           "Board " + label(board_mm) + " x " + label(board_mm) +
               ", origin at the centre, x to the front edge (up), y right");
  ty += 7;
  auto light_lines = [&](const MoireTarget& t, const char* who, const Vec2& offset, double yaw) {
    for (const MoireLight& l : t.lights) {
      svg.text(tx, ty, 3.2,
               std::string(who) + " light " + l.id + " (" + colour_name(t.light_colour) +
                   "): hole d " + label(2000.0 * l.radius_m) + " at x " +
                   label(1000.0 * l.position_m.x()) + ", y " + label(1000.0 * l.position_m.y()) +
                   (offset.norm() > 0 || yaw != 0 ? " (inner frame)" : ""));
      ty += 4.8;
    }
  };
  light_lines(outer, "MT-1", Vec2::Zero(), 0);
  ty += 2;
  light_lines(m, "Inner", in.offset_m, in.yaw_rad);
  ty += 2;
  for (const MoireWindow& w : m.windows) {
    svg.text(tx, ty, 3.2,
             "Inner window " + w.name + ": x " + label(1000.0 * w.min_m.x()) + ".." +
                 label(1000.0 * w.max_m.x()) + ", y " + label(1000.0 * w.min_m.y()) + ".." +
                 label(1000.0 * w.max_m.y()) + ", lambda " + label(1000.0 * w.wavelength_m));
    ty += 4.8;
  }
  // Section (vertical scale 4:1): three films in the 12 mm stack.
  ty += 6;
  svg.text(tx, ty, 3.5, "Section (vertical scale 4:1):");
  ty += 4;
  const double sx = tx, sw = 140, k = 4.0, d_in = 1000.0 * m.gap_m, d_out = 1000.0 * outer.gap_m;
  svg.rect(sx, ty, sw, 0.6 * k, "layer-top-ruling", "fill:#000");
  svg.text(sx + sw + 3, ty + 2, 3, "top film (z = 0): MT-1 and inner top rulings");
  svg.rect(sx, ty + 0.6 * k, sw, d_in * k, "layer-gap-inner",
           "fill:#cde;stroke:#000;stroke-width:0.2", " data-gap-mm=\"" + num(d_in) + "\"");
  svg.text(sx + sw + 3, ty + 0.6 * k + d_in * k / 2, 3,
           "acrylic " + label(d_in) + " mm, n = " + num(m.refractive_index));
  const double ym = ty + 0.6 * k + d_in * k;
  svg.rect(sx, ym, sw, 0.6 * k, "layer-inner-bottom-ruling", "fill:#000");
  svg.text(sx + sw + 3, ym + 2, 3, "inner bottom film (z = " + label(d_in) + " mm)");
  svg.rect(sx, ym + 0.6 * k, sw, (d_out - d_in) * k, "layer-gap-outer",
           "fill:#cde;stroke:#000;stroke-width:0.2", " data-gap-mm=\"" + num(d_out - d_in) + "\"");
  svg.text(sx + sw + 3, ym + 0.6 * k + (d_out - d_in) * k / 2, 3,
           "acrylic " + label(d_out - d_in) + " mm (MT-1's gap d = " + label(d_out) + " mm)");
  const double yb = ym + 0.6 * k + (d_out - d_in) * k;
  svg.rect(sx, yb, sw, 0.6 * k, "layer-bottom-ruling", "fill:#000");
  svg.text(sx + sw + 3, yb + 2, 3, "MT-1 bottom film (z = " + label(d_out) + " mm)");
  svg.rect(sx, yb + 0.6 * k + 2, sw, 3 * k, "layer-diffuser",
           "fill:#eee;stroke:#000;stroke-width:0.2");
  svg.text(sx + sw + 3, yb + 0.6 * k + 2 + 1.5 * k, 3, "diffuser + uniform white backlight");
  ty = yb + 0.6 * k + 2 + 3 * k + 10;
  for (const char* line :
       {"MT-1's lights: red LEDs behind 10 mm diffusers; the inner cell's: 3 mm blue LEDs,",
        "flush with the top face. The films in the stack must be clear where they carry no",
        "bars (MT-1's windows look through the inner bottom film). Measure each window's delta",
        "once built (docs/building-a-target.md) and write it as misalignment_m."}) {
    svg.text(tx, ty, 3.2, line);
    ty += 4.5;
  }
  svg.scale_bar(p.margin, height - 12);
  return svg.finish();
}

std::string nested_h_marker_svg(const HMarkerTarget& outer, const InnerMarker& in, double scale) {
  const HMarkerTarget& h = std::get<HMarkerTarget>(in.target);
  std::string base = h_marker_svg(outer, scale);
  const double s = 1000.0 * scale;
  const double r_out =
      std::max(outer.ring_outer_radius_m, 0.5 * std::hypot(outer.length_m, outer.width_m));
  const double c = 20.0 + r_out * s + 10.0;  // h_marker_svg's page centre
  const std::string ink = h.polarity == MarkerPolarity::kDarkOnLight ? "#000" : "#fff";
  std::string pts;
  for (const Vec2& v : h.vertices()) {
    const Vec2 t = inner_to_target(in, v);
    pts += num(c + s * t.y()) + "," + num(c - s * t.x()) + " ";
  }
  pts.pop_back();
  std::string add = "<polygon class=\"inner-h\" points=\"" + pts + "\" style=\"fill:" + ink +
                    "\"/>\n<text x=\"" + num(20.0) + "\" y=\"" + num(8.0) +
                    "\" style=\"font-family:sans-serif;font-size:3.5px;text-anchor:start\">" +
                    "inner H at " + num(scale) + " x: " + label(s * h.length_m) + " x " +
                    label(s * h.width_m) + " mm, stroke " + label(s * h.stroke_m) + ", turned " +
                    label(in.yaw_rad * (180.0 / 3.14159265358979323846)) +
                    " deg, dark ink on the crossbar</text>\n";
  const std::size_t end = base.rfind("</svg>");
  base.insert(end, add);
  return base;
}

std::vector<std::pair<std::string, std::string>> nested_sheets(const TargetFile& t,
                                                               const std::string& stem,
                                                               double scale) {
  std::vector<std::pair<std::string, std::string>> files;
  if (!t.inner) {
    throw std::invalid_argument(t.source + ": not a nested target");
  }
  if (const auto* m = std::get_if<MoireTarget>(&t.target)) {
    if (scale != 1.0) {
      throw std::invalid_argument(
          "--scale: the moire rulings are printed at 1:1 only (lambda and d are what the "
          "estimator measures with)");
    }
    files.emplace_back(stem + "-top-ruling.svg",
                       nested_ruling_svg(*m, *t.inner, NestedLayer::kTop));
    files.emplace_back(stem + "-bottom-ruling.svg",
                       nested_ruling_svg(*m, *t.inner, NestedLayer::kOuterBottom));
    files.emplace_back(stem + "-inner-bottom-ruling.svg",
                       nested_ruling_svg(*m, *t.inner, NestedLayer::kInnerBottom));
    files.emplace_back(stem + "-assembly.svg", nested_assembly_svg(*m, *t.inner));
  } else {
    char sc[32];
    std::snprintf(sc, sizeof sc, "%g", scale);
    files.emplace_back(stem + "-marker-x" + sc + ".svg",
                       nested_h_marker_svg(std::get<HMarkerTarget>(t.target), *t.inner, scale));
  }
  return files;
}

}  // namespace deckhand::artwork
