#pragma once
// The SVG writer behind the artwork (artwork.cpp, nested_artwork.cpp): numbers with 4 decimals,
// a page in millimetres, the target-to-page mapping (front edge up) and the elements both
// files draw (ruling bars of a window, light marks). Internal to src/artwork.
//
// Reentrant (value types and pure functions).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "targets/target_file.h"

namespace deckhand::artwork::detail {

inline std::string num(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.4f", v);
  std::string s = b;
  // Trim trailing zeros (and the point) so the files stay readable; the value is unchanged.
  while (!s.empty() && s.back() == '0') {
    s.pop_back();
  }
  if (!s.empty() && s.back() == '.') {
    s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

inline std::string label(double mm) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", mm);
  return b;
}

// SVG text with the page in millimetres.
class Svg {
 public:
  Svg(double width_mm, double height_mm, const std::string& title) {
    s_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         num(width_mm) + "mm\" height=\"" + num(height_mm) + "mm\" viewBox=\"0 0 " + num(width_mm) +
         " " + num(height_mm) + "\">\n<title>" + title + "</title>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& cls,
            const std::string& style, const std::string& extra = "") {
    s_ += "<rect class=\"" + cls + "\" x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" +
          num(w) + "\" height=\"" + num(h) + "\" style=\"" + style + "\"" + extra + "/>\n";
  }
  void circle(double cx, double cy, double r, const std::string& cls, const std::string& style,
              const std::string& extra = "") {
    s_ += "<circle class=\"" + cls + "\" cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" +
          num(r) + "\" style=\"" + style + "\"" + extra + "/>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& cls, double width) {
    s_ += "<line class=\"" + cls + "\" x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" +
          num(x2) + "\" y2=\"" + num(y2) + "\" style=\"stroke:#000;stroke-width:" + num(width) +
          "\"/>\n";
  }
  void polygon(const std::string& points, const std::string& cls, const std::string& style) {
    s_ += "<polygon class=\"" + cls + "\" points=\"" + points + "\" style=\"" + style + "\"/>\n";
  }
  void text(double x, double y, double size, const std::string& t,
            const std::string& anchor = "start") {
    s_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) +
          "\" style=\"font-family:sans-serif;"
          "font-size:" +
          num(size) + "px;text-anchor:" + anchor + "\">" + t + "</text>\n";
  }
  void raw(const std::string& t) { s_ += t; }
  std::string finish() { return s_ + "</svg>\n"; }

  // A 100 mm bar with 10 mm ticks, left end at (x, y).
  void scale_bar(double x, double y) {
    rect(x, y, 100, 2, "scale-bar", "fill:#000", " data-length-mm=\"100\"");
    for (int i = 0; i <= 10; ++i) {
      line(x + 10 * i, y - (i % 5 == 0 ? 3 : 1.5), x + 10 * i, y, "scale-tick", 0.2);
    }
    text(x + 50, y + 6.5, 3.5, "100 mm: measure this to check the print scale", "middle");
  }

 private:
  std::string s_;
};

inline constexpr double kMargin = 20.0;  // mm around the board

// Target frame T [m] → page [mm], front edge (+x) up, +y right.
// Target frame T [m] → page [mm], front edge (+x) up, +y right; `mirrored`: +y left, the page
// as seen from below (a sheet laid toner side down reads as T from above through its film).
struct Page {
  double half_mm, margin;
  bool mirrored = false;
  double px(double y_m) const { return margin + half_mm + (mirrored ? -1000.0 : 1000.0) * y_m; }
  double py(double x_m) const { return margin + half_mm - 1000.0 * x_m; }
  // Left page edge of the span [y0, y1] of T.
  double left(double y0_m, double y1_m) const { return mirrored ? px(y1_m) : px(y0_m); }
};

inline void crosshair(Svg& svg, double x, double y, double arm, const std::string& cls) {
  svg.line(x - arm, y, x + arm, y, cls, 0.15);
  svg.line(x, y - arm, x, y + arm, cls, 0.15);
}

// One window's ruling bars (opaque where the phase (s − s0)/λ is within 1/4 of a half-integer)
// and its outline, in the target's own coordinates; `prefix` goes before the classes ("" or
// "inner-").
inline void window_bars(Svg& svg, const Page& p, const MoireWindow& w, const std::string& prefix) {
  const double x0 = p.left(w.min_m.y(), w.max_m.y()), y0 = p.py(w.max_m.x());
  const double ww = 1000.0 * (w.max_m.y() - w.min_m.y());
  const double wh = 1000.0 * (w.max_m.x() - w.min_m.x());
  const bool along_x = w.axis == MoireAxis::kX;
  const double lo = along_x ? w.min_m.x() : w.min_m.y();
  const double hi = along_x ? w.max_m.x() : w.max_m.y();
  const long long k0 = static_cast<long long>(std::floor((lo - w.start_m) / w.wavelength_m)) - 1;
  const long long k1 = static_cast<long long>(std::ceil((hi - w.start_m) / w.wavelength_m)) + 1;
  const std::string data = " data-window=\"" + w.name + "\"";
  for (long long k = k0; k <= k1; ++k) {
    const double a = std::max(lo, w.start_m + w.wavelength_m * (k + 0.25));
    const double b = std::min(hi, w.start_m + w.wavelength_m * (k + 0.75));
    if (b <= a) {
      continue;
    }
    if (along_x) {
      svg.rect(x0, p.py(b), ww, 1000.0 * (b - a), prefix + "bar", "fill:#000", data);
    } else {
      svg.rect(p.left(a, b), y0, 1000.0 * (b - a), wh, prefix + "bar", "fill:#000", data);
    }
  }
  svg.rect(x0, y0, ww, wh, prefix + "window", "fill:none;stroke:#000;stroke-width:0.1", data);
}

// A light's drilled-hole outline, crosshair and letter.
inline void light_mark(Svg& svg, const Page& p, const MoireLight& l, const std::string& prefix) {
  const double cx = p.px(l.position_m.y()), cy = p.py(l.position_m.x());
  svg.circle(cx, cy, 1000.0 * l.radius_m, prefix + "light",
             "fill:none;stroke:#000;stroke-width:0.15",
             std::string(" data-light=\"") + l.id + "\"");
  crosshair(svg, cx, cy, 1000.0 * l.radius_m + 2, prefix + "light-mark");
  svg.text(cx + 1000.0 * l.radius_m + 2, cy - 2, 3.5, std::string(1, l.id));
}

}  // namespace deckhand::artwork::detail
