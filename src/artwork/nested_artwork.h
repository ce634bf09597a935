#pragma once
// Printable artwork of the nested targets (issue 20; SPEC §8 MT-1N, §9 H-1N), as SVG in
// millimetres like artwork.h (front edge up, 100 mm scale bar, classes for tools and tests;
// the inner marker's elements carry the prefix "inner-").
//
//   MT-1N  four sheets: the top ruling film (MT-1's windows and the inner cell's, both at
//          z = 0), MT-1's bottom ruling film (z = 12 mm, as mt1_ruling_svg), the inner cell's
//          bottom ruling film (z = 4 mm, laminated between the 4 mm and the 8 mm acrylic), and
//          the drilling and assembly drawing (both sets of lights, the three films in section).
//          Every film carries the same registration marks, 10 mm outside MT-1's corners.
//   H-1N   one sheet: H-1 and its ring with the inner H in dark ink on the crossbar.
//
// Reentrant (pure functions returning text).
#include <string>
#include <utility>
#include <vector>

#include "artwork/artwork.h"

namespace deckhand::artwork {

enum class NestedLayer { kTop, kOuterBottom, kInnerBottom };

std::string nested_ruling_svg(const MoireTarget& outer, const InnerMarker& inner,
                              NestedLayer layer);
std::string nested_assembly_svg(const MoireTarget& outer, const InnerMarker& inner);
std::string nested_h_marker_svg(const HMarkerTarget& outer, const InnerMarker& inner, double scale);

// Every sheet of a nested target file: (file name, SVG text), names from `stem`. Throws
// std::invalid_argument for a moiré target with scale ≠ 1 (its rulings print 1:1 only).
std::vector<std::pair<std::string, std::string>> nested_sheets(const TargetFile& target,
                                                               const std::string& stem,
                                                               double scale);

}  // namespace deckhand::artwork
