#include "targets/target_file.h"

#include <stdexcept>

#include "targets/nested_target.h"

namespace deckhand {

const MoireLight& MoireTarget::light(char id) const {
  for (const auto& l : lights) {
    if (l.id == id) {
      return l;
    }
  }
  throw std::out_of_range(std::string("no moire light ") + id);
}

const MoireWindow* MoireTarget::window(const std::string& n) const {
  for (const auto& w : windows) {
    if (w.name == n) {
      return &w;
    }
  }
  return nullptr;
}

std::array<Vec2, 12> HMarkerTarget::vertices() const {
  const double L = length_m / 2, W = width_m / 2, I = W - stroke_m, C = crossbar_height_m / 2;
  return {Vec2{-L, -W}, Vec2{L, -W}, Vec2{L, -I}, Vec2{C, -I}, Vec2{C, I},   Vec2{L, I},
          Vec2{L, W},   Vec2{-L, W}, Vec2{-L, I}, Vec2{-C, I}, Vec2{-C, -I}, Vec2{-L, -I}};
}

namespace {

Vec2 read_xy(TableReader& t, std::string_view key, double limit) {
  auto v = t.numbers(key, 2, 2, -limit, limit);
  return {v[0], v[1]};
}

MoireTarget read_moire(TableReader& root) {
  MoireTarget m;
  m.name = root.string("name");
  m.board_size_m = root.number("board_size_m", 0.01, 10.0);
  m.gap_m = root.number("gap_m", 1e-4, 0.2);
  m.refractive_index = root.number("refractive_index", 1.0, 3.0);
  {
    TableReader lights = root.table("lights");
    const char ids[5] = {'A', 'B', 'C', 'D', 'E'};
    for (int i = 0; i < 5; ++i) {
      const std::string key(1, ids[i]);
      TableReader l = lights.table(key);
      m.lights[static_cast<std::size_t>(i)].id = ids[i];
      m.lights[static_cast<std::size_t>(i)].position_m = read_xy(l, "position_m", 10.0);
      m.lights[static_cast<std::size_t>(i)].radius_m = l.number("radius_m", 1e-4, 0.5);
      l.finish();
    }
    lights.finish();
  }
  auto windows = root.tables("windows");
  if (windows.size() != 4) {
    root.fail("windows", "a moire target needs exactly 4 [[windows]] (FX, CX, FY, CY), found " +
                             std::to_string(windows.size()));
  }
  for (auto& t : windows) {
    MoireWindow w;
    w.name = t.choice("name", {"FX", "CX", "FY", "CY"});
    w.wavelength_m = t.number("wavelength_m", 1e-5, 0.1);
    w.axis = t.choice("axis", {"x", "y"}) == "x" ? MoireAxis::kX : MoireAxis::kY;
    const auto xr = t.numbers("x_range_m", 2, 2, -10.0, 10.0);
    const auto yr = t.numbers("y_range_m", 2, 2, -10.0, 10.0);
    if (xr[0] >= xr[1] || yr[0] >= yr[1]) {
      t.fail("x_range_m", "ranges must be [min, max] with min < max");
    }
    w.min_m = {xr[0], yr[0]};
    w.max_m = {xr[1], yr[1]};
    w.start_m = t.number("start_m", -10.0, 10.0);
    w.misalignment_m = t.number_or("misalignment_m", 0.0, -0.1, 0.1);
    w.fine = w.name[0] == 'F';
    if ((w.name[1] == 'X') != (w.axis == MoireAxis::kX)) {
      t.fail("axis", "window " + w.name + " must measure along " + (w.name[1] == 'X' ? "x" : "y"));
    }
    t.finish();
    if (m.window(w.name) != nullptr) {
      t.fail("name", "window " + w.name + " defined twice");
    }
    m.windows.push_back(w);
  }
  m.light_colour = root.choice_or("light_colour", "red", {"red", "blue"}) == "red"
                       ? LightColour::kRed
                       : LightColour::kBlue;
  return m;
}

HMarkerTarget read_h(TableReader& root) {
  HMarkerTarget h;
  h.name = root.string("name");
  h.length_m = root.number("length_m", 0.01, 100.0);
  h.width_m = root.number("width_m", 0.01, 100.0);
  h.stroke_m = root.number("stroke_m", 0.001, 50.0);
  h.crossbar_height_m = root.number("crossbar_height_m", 0.001, 50.0);
  if (2 * h.stroke_m >= h.width_m) {
    root.fail("stroke_m", "two strokes must be narrower than width_m");
  }
  if (h.crossbar_height_m >= h.length_m) {
    root.fail("crossbar_height_m", "crossbar must be shorter than length_m");
  }
  h.ring_outer_radius_m = root.number_or("ring_outer_radius_m", 0.0, 0.0, 100.0);
  h.ring_width_m = root.number_or("ring_width_m", 0.0, 0.0, 100.0);
  if (h.ring_width_m > h.ring_outer_radius_m) {
    root.fail("ring_width_m", "ring wider than its radius");
  }
  h.polarity = root.choice_or("polarity", "light-on-dark", {"light-on-dark", "dark-on-light"}) ==
                       "light-on-dark"
                   ? MarkerPolarity::kLightOnDark
                   : MarkerPolarity::kDarkOnLight;
  return h;
}

}  // namespace

MoireTarget read_moire_target(TableReader& table) {
  return read_moire(table);
}

HMarkerTarget read_h_marker_target(TableReader& table) {
  return read_h(table);
}

TargetFile read_target_file(TableReader& root) {
  TargetFile f;
  f.source = root.source();
  const std::string kind = root.choice("kind", {"moire", "h-marker"});
  if (kind == "moire") {
    f.target = read_moire(root);
  } else {
    f.target = read_h(root);
  }
  if (auto inner = root.optional_table("inner")) {
    f.inner = read_inner_marker(*inner, f.target);
  }
  root.finish();
  return f;
}

TargetFile load_target_file(const std::string& path) {
  TomlDocument doc = TomlDocument::load(path);
  TableReader root = doc.root();
  return read_target_file(root);
}

}  // namespace deckhand
