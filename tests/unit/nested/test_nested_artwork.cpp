// The nested targets' printable artwork (src/artwork/nested_artwork.h), parsed back: MT-1N's top
// film carries MT-1's bars exactly as MT-1's own sheet and the inner cell's bars at their own
// wavelength and place; the inner bottom film only the inner cell's; every film the same
// registration marks; the assembly both sets of lights and the three films in section; H-1N's
// sheet H-1 as H-1's own with the inner H's 12 vertices where the target file puts them.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "artwork/nested_artwork.h"
#include "targets/nested_target.h"

namespace deckhand::artwork {
namespace {

TargetFile load_nested(const char* name) {
  return load_target_file(std::string(DECKHAND_SOURCE_DIR "/config/targets/") + name + ".toml");
}

struct SvgElement {
  std::string tag;
  std::map<std::string, std::string> attr;
  double num(const std::string& k) const { return std::stod(attr.at(k)); }
  std::string cls() const { return attr.count("class") ? attr.at("class") : ""; }
};

std::vector<SvgElement> parse_svg(const std::string& svg) {
  std::vector<SvgElement> out;
  std::size_t p = 0;
  while ((p = svg.find('<', p)) != std::string::npos) {
    const std::size_t end = svg.find('>', p);
    if (!std::isalpha(static_cast<unsigned char>(svg[p + 1]))) {
      p = end;
      continue;
    }
    SvgElement e;
    std::size_t q = p + 1;
    while (q < end && std::isalpha(static_cast<unsigned char>(svg[q]))) {
      ++q;
    }
    e.tag = svg.substr(p + 1, q - p - 1);
    for (;;) {
      const std::size_t eq = svg.find("=\"", q);
      if (eq == std::string::npos || eq > end) {
        break;
      }
      std::size_t n0 = eq;
      while (n0 > q && svg[n0 - 1] != ' ') {
        --n0;
      }
      const std::size_t v1 = svg.find('"', eq + 2);
      e.attr[svg.substr(n0, eq - n0)] = svg.substr(eq + 2, v1 - eq - 2);
      q = v1 + 1;
    }
    out.push_back(e);
    p = end;
  }
  return out;
}

std::vector<SvgElement> of_class(const std::vector<SvgElement>& all, const std::string& c) {
  std::vector<SvgElement> v;
  for (const auto& e : all) {
    if (e.cls() == c) {
      v.push_back(e);
    }
  }
  return v;
}

TEST(NestedArtwork, Mt1nFilmsCarryBothCellsAtExactScale) {
  const TargetFile tf = load_nested("mt1-nested");
  const auto& outer = std::get<MoireTarget>(tf.target);
  const auto& inner = std::get<MoireTarget>(tf.inner->target);
  const std::string top = nested_ruling_svg(outer, *tf.inner, NestedLayer::kTop);
  const auto all = parse_svg(top);
  // MT-1's bars are MT-1's own sheet's, element for element.
  const auto mine = of_class(all, "bar");
  const auto ref = of_class(parse_svg(mt1_ruling_svg(outer, RulingLayer::kTop)), "bar");
  ASSERT_EQ(mine.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_EQ(mine[i].attr, ref[i].attr);
  }
  // The inner cell's bars: for each window, pitch λ, 50 % duty, inside the window, starting at
  // s0 + λ/4 (page: origin of T at (150, 150) mm, +x up, +y LEFT: the top sheet is printed
  // mirrored, laid toner side down; I = T for MT-1N).
  const auto px = [](double y_m) { return 150 - 1000 * y_m; };
  const auto py = [](double x_m) { return 150 - 1000 * x_m; };
  for (const MoireWindow& w : inner.windows) {
    std::vector<std::pair<double, double>> iv;
    for (const auto& b : of_class(all, "inner-bar")) {
      if (b.attr.at("data-window") != w.name) {
        continue;
      }
      if (w.axis == MoireAxis::kX) {
        const double hi = (150 - b.num("y")) / 1000, lo = hi - b.num("height") / 1000;
        iv.emplace_back(lo, hi);
        EXPECT_NEAR(b.num("x"), px(w.max_m.y()), 1e-4);
      } else {
        const double hi = (150 - b.num("x")) / 1000, lo = hi - b.num("width") / 1000;
        iv.emplace_back(lo, hi);
        EXPECT_NEAR(b.num("y"), py(w.max_m.x()), 1e-4);
      }
    }
    ASSERT_GT(iv.size(), 20u) << w.name;
    const double lam = w.wavelength_m;
    for (const auto& [lo, hi] : iv) {
      const double lo_s = w.axis == MoireAxis::kX ? w.min_m.x() : w.min_m.y();
      const double hi_s = w.axis == MoireAxis::kX ? w.max_m.x() : w.max_m.y();
      // Every bar is opaque where cos(2π(s − s0)/λ) < 0: its middle is there, its ends at the
      // zero crossings or the window's edges.
      const double mid = 0.5 * (lo + hi);
      EXPECT_LT(std::cos(2 * kPi * (mid - w.start_m) / lam), 0) << w.name << " " << mid;
      EXPECT_LE(hi - lo, 0.5 * lam + 2e-7) << w.name;
      EXPECT_GE(lo, lo_s - 1e-7);
      EXPECT_LE(hi, hi_s + 1e-7);
    }
  }
  EXPECT_EQ(of_class(all, "inner-light").size(), 5u);
  EXPECT_EQ(of_class(all, "light").size(), 5u);
  // The inner bottom film: the inner cell only, and the same registration marks.
  const auto bottom = parse_svg(nested_ruling_svg(outer, *tf.inner, NestedLayer::kInnerBottom));
  EXPECT_TRUE(of_class(bottom, "bar").empty());
  EXPECT_EQ(of_class(bottom, "inner-bar").size(), of_class(all, "inner-bar").size());
  const auto reg_top = of_class(all, "registration"), reg_bot = of_class(bottom, "registration");
  ASSERT_EQ(reg_top.size(), reg_bot.size());
  for (std::size_t i = 0; i < reg_top.size(); ++i) {
    EXPECT_EQ(reg_top[i].attr, reg_bot[i].attr);
  }
  // MT-1's bottom film is MT-1's own, byte for byte.
  EXPECT_EQ(nested_ruling_svg(outer, *tf.inner, NestedLayer::kOuterBottom),
            mt1_ruling_svg(outer, RulingLayer::kBottom));
  // The assembly: both sets of lights (the inner ones blue) and the films in section.
  const auto asm_all = parse_svg(nested_assembly_svg(outer, *tf.inner));
  const auto il = of_class(asm_all, "inner-light");
  ASSERT_EQ(il.size(), 5u);
  EXPECT_NE(il[0].attr.at("style").find("fill:#00c"), std::string::npos);
  EXPECT_NEAR(il[1].num("r"), 1.5, 1e-9);
  EXPECT_EQ(of_class(asm_all, "layer-gap-inner").at(0).attr.at("data-gap-mm"), "4");
  EXPECT_EQ(of_class(asm_all, "layer-gap-outer").at(0).attr.at("data-gap-mm"), "8");
  EXPECT_EQ(of_class(asm_all, "layer-inner-bottom-ruling").size(), 1u);
}

TEST(NestedArtwork, H1nInnerHOnTheCrossbarAtAnyScale) {
  const TargetFile tf = load_nested("h1-nested");
  const auto& outer = std::get<HMarkerTarget>(tf.target);
  const auto& inner = std::get<HMarkerTarget>(tf.inner->target);
  for (double scale : {1.0, 10.0}) {
    const std::string svg = nested_h_marker_svg(outer, *tf.inner, scale);
    const auto all = parse_svg(svg);
    // H-1's own sheet is all there, unchanged, before the inner H.
    const std::string ref = h_marker_svg(outer, scale);
    EXPECT_EQ(svg.compare(0, ref.size() - 7, ref, 0, ref.size() - 7), 0);
    const auto ih = of_class(all, "inner-h");
    ASSERT_EQ(ih.size(), 1u);
    EXPECT_NE(ih[0].attr.at("style").find("fill:#000"), std::string::npos);
    // The 12 vertices: page centre c, T's +x up and +y right, in mm × scale.
    const double c =
        20.0 +
        std::max(outer.ring_outer_radius_m, 0.5 * std::hypot(outer.length_m, outer.width_m)) *
            1000 * scale +
        10.0;
    std::vector<double> v;
    std::string pts = ih[0].attr.at("points");
    for (char& ch : pts) {
      if (ch == ',') {
        ch = ' ';
      }
    }
    std::size_t pos = 0;
    while (pos < pts.size()) {
      std::size_t used = 0;
      v.push_back(std::stod(pts.substr(pos), &used));
      pos += used;
      while (pos < pts.size() && pts[pos] == ' ') {
        ++pos;
      }
    }
    ASSERT_EQ(v.size(), 24u);
    const auto verts = inner.vertices();
    for (std::size_t i = 0; i < 12; ++i) {
      const Vec2 t = inner_to_target(*tf.inner, verts[i]);
      EXPECT_NEAR(v[2 * i], c + 1000 * scale * t.y(), 1e-4) << i;
      EXPECT_NEAR(v[2 * i + 1], c - 1000 * scale * t.x(), 1e-4) << i;
      // On the crossbar, clear of its edges (|x| <= 20 mm): at most 7.2 mm from the centre.
      EXPECT_LE(std::fabs(t.x()), 0.0072 + 1e-12);
    }
  }
}

TEST(NestedArtwork, SheetsPerFamilyAndScaleRule) {
  const auto m = nested_sheets(load_nested("mt1-nested"), "mt1-nested", 1.0);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[2].first, "mt1-nested-inner-bottom-ruling.svg");
  EXPECT_THROW(nested_sheets(load_nested("mt1-nested"), "x", 2.0), std::invalid_argument);
  const auto h = nested_sheets(load_nested("h1-nested"), "h1-nested", 10.0);
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0].first, "h1-nested-marker-x10.svg");
  EXPECT_THROW(nested_sheets(load_nested("mt1"), "x", 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace deckhand::artwork
