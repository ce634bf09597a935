#pragma once
// Builds the NestedEstimator of a nested target file (SPEC §8 MT-1N, §9 H-1N): the family's
// estimator twice, each with its own target model, and the family's handover defaults.
//
//   moiré  two MoireEstimators (the inner cell's finds its own light colour); key points: the
//          five lights of each. Defaults: leave at 25 px, return at 60 px, inner ≥ 60 px; the
//          inner cell is read from each frame alone (inner_history = false: with a history,
//          a wrong fine wrap was carried over tens of frames below 0.15 m, where its coarse
//          windows leave the view; each frame alone, its lights predict the wrap: 100 %).
//   H      two HMarkerEstimators; the inner one with the [hmarker] settings except its distance
//          limits ([nested] inner_min/max_altitude_m, default 0.04–1.5 m), no ring cue (it has
//          no ring) and the cascade constants of an H that size: the outer's curves with the
//          altitude scaled by the size ratio (an inner H k times smaller at h looks like the
//          outer at h/k), unless inner_cascade_file gives measured ones. Key points: the 12
//          vertices of each; the H's half-turn symmetry is declared. Defaults: leave at −150 px
//          (the outer H is still read, as well as whole, with two vertices that far out of
//          view), return at −100 px, inner ≥ 40 px; the inner H is read from each frame
//          alone too (inner_history = false: 1.7 mm lateral RMS at 0.2–0.3 m against 2.7 mm
//          tracked, worst 5 mm against 21 mm, for 1.4× the time).
//
// Free functions; reentrant.
#include <memory>

#include "geometry/camera_file.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_settings.h"
#include "vision/moire/moire_settings.h"
#include "vision/nested/nested_estimator.h"
#include "vision/nested/nested_settings.h"

namespace deckhand::nested {

// Throws std::invalid_argument when the file is not nested.
std::unique_ptr<NestedEstimator> make_nested_estimator(
    const CameraFile& camera, const TargetFile& target, const moire::MoireSettings& moire,
    const hmarker::HMarkerSettings& hmarker, const NestedConfig& config,
    const CameraMount& mount = CameraMount::spec_default());

// The pieces, for tests and tools.
NestedSettings nested_settings_for(const TargetFile& target, const NestedConfig& config);
hmarker::HMarkerSettings inner_h_settings(const hmarker::HMarkerSettings& outer_settings,
                                          const HMarkerTarget& outer, const InnerMarker& inner,
                                          const NestedConfig& config);
// An H k times the size of the one `p` was fitted for: curves and hypotheses rescaled.
hmarker::CascadeParams scaled_cascade(const hmarker::CascadeParams& p, double k);

}  // namespace deckhand::nested
