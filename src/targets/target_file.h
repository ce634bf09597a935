#pragma once
// Landing-target definitions (config/targets/*.toml; SPEC §3 MT-1, §4 H-1). Every dimension
// is a file parameter, so a user's own build of a target (or a different marker) is a new
// file, not new code. All coordinates in the target frame T, metres. Value types; reentrant.
#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "config/toml_reader.h"
#include "geometry/pose.h"

namespace deckhand {

// ---- moiré target (seed 000) -------------------------------------------------------------
struct MoireLight {
  char id = '?';  // 'A'..'E'
  Vec2 position_m = Vec2::Zero();
  double radius_m = 0.005;
};

enum class MoireAxis { kX, kY };
// Colour of a moiré target's lights. MT-1's are red (SPEC §3); a nested inner cell's lights have
// the other colour, so neither marker's light detector sees the other's lights (SPEC §8).
enum class LightColour { kRed, kBlue };

struct MoireWindow {
  std::string name;         // FX, CX, FY, CY
  double wavelength_m = 0;  // λ of both rulings
  MoireAxis axis = MoireAxis::kX;
  Vec2 min_m = Vec2::Zero();  // x range [min.x, max.x], y range [min.y, max.y]
  Vec2 max_m = Vec2::Zero();
  double start_m = 0;         // s0: the window's start along its axis
  double misalignment_m = 0;  // δ: bottom ruling shift along s (calibrated per target)
  bool fine = true;
};

struct MoireTarget {
  std::string name;
  double board_size_m = 0.26;
  double gap_m = 0.012;                // d: top ruling at z = 0, bottom at z = +d
  double refractive_index = 1.49;      // of the gap filler (acrylic)
  std::array<MoireLight, 5> lights{};  // A, B, C, D, E in that order
  std::vector<MoireWindow> windows;    // FX, CX, FY, CY
  LightColour light_colour = LightColour::kRed;
  const MoireLight& light(char id) const;
  const MoireWindow* window(const std::string& name) const;
};

// ---- "H" landing marker (seed 001) ---------------------------------------------------------
enum class MarkerPolarity { kLightOnDark, kDarkOnLight };

struct HMarkerTarget {
  std::string name;
  // The H: two uprights along x and a crossbar, centred on the origin.
  double length_m = 0.30;           // along x
  double width_m = 0.18;            // along y, outer edges of the uprights
  double stroke_m = 0.04;           // upright width
  double crossbar_height_m = 0.04;  // crossbar extent along x
  // Ring around it (outer radius 0; width 0 = no ring).
  double ring_outer_radius_m = 0.30;
  double ring_width_m = 0.04;
  MarkerPolarity polarity = MarkerPolarity::kLightOnDark;
  // The 12 outline vertices of the H in walking order, starting at the (-x, -y) corner: seen
  // from above with x up and y right, the walk runs clockwise (up the outer edge of the -y
  // upright first).
  std::array<Vec2, 12> vertices() const;
};

using TargetDefinition = std::variant<MoireTarget, HMarkerTarget>;

// A nested inner marker (SPEC §8, §9; targets/nested_target.h): a small marker of the same
// family inside the outer one, seen where the outer leaves the view. Its own frame I lies in
// the plane of T, turned by yaw about z_T and shifted by offset.
struct InnerMarker {
  TargetDefinition target;  // same kind as the outer
  Vec2 offset_m = Vec2::Zero();
  double yaw_rad = 0;
  Pose target_from_inner;  // R_TI (about z), p_TI = (offset, 0)
};

struct TargetFile {
  TargetDefinition target;  // the outer (or only) marker
  std::string source;
  std::optional<InnerMarker> inner;  // [inner] of a nested target file
  bool is_moire() const { return std::holds_alternative<MoireTarget>(target); }
  bool is_h_marker() const { return std::holds_alternative<HMarkerTarget>(target); }
  bool is_nested() const { return inner.has_value(); }
};

TargetFile load_target_file(const std::string& path);
TargetFile read_target_file(TableReader& root);
// The keys of one marker of each kind (what read_target_file reads at the top level; a nested
// file's [inner] table holds the same keys).
MoireTarget read_moire_target(TableReader& table);
HMarkerTarget read_h_marker_target(TableReader& table);

}  // namespace deckhand
