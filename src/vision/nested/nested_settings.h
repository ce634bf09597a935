#pragma once
// The [nested] table of the daemon config (`deckhand replay --config`): how a nested target's
// estimator hands over between its markers. Every key is optional; a margin left out takes the
// family's default (nested_factory.h), measured on renders (docs/close-range.md).
//
//   [nested]
//   leave_margin_px = 25           # outer → inner when an outer key point is this close to the
//                                  # image border (negative: that far outside it)
//   return_margin_px = 60          # inner → outer when all are this far inside again
//   inner_min_size_px = 60         # the inner marker is never preferred smaller than this
//   prediction_max_age_s = 0.5     # the last output predicts this frame's marker this long
//   history_max_gap_s = 0.5        # an estimator not run this long is reset before it runs
//   retry_after_failure_s = 0.3    # a marker that failed where preferred waits this long
//   inner_history = false          # the inner estimator keeps its history between frames
//                                  # (default false: each frame read alone, docs/close-range.md)
//   inner_min_altitude_m = 0.04    # H family: the inner H's distance limits (the outer's are
//   inner_max_altitude_m = 1.5     # [hmarker] min/max_altitude_m)
//   inner_cascade_file = "..."     # H family: cascade constants measured for the inner H
//                                  # (`deckhand hmarker calibrate`); else the outer's, scaled
//
// Value type; reentrant.
#include <optional>

#include "config/toml_reader.h"
#include "vision/hmarker/cascade.h"

namespace deckhand::nested {

struct NestedConfig {
  std::optional<double> leave_margin_px, return_margin_px, inner_min_size_px;
  double prediction_max_age_s = 0.5;
  double history_max_gap_s = 0.5;
  double retry_after_failure_s = 0.3;
  std::optional<bool> inner_history;
  std::optional<double> inner_min_altitude_m, inner_max_altitude_m;
  std::optional<hmarker::CascadeParams> inner_cascade;
};

// Reads the [nested] table (unknown keys are errors, naming the file, line and key).
NestedConfig read_nested_settings(TableReader& table);

}  // namespace deckhand::nested
