#pragma once
// Builds the PoseEstimator a target file calls for. One branch per target kind: moiré targets
// get the MoireEstimator, H markers the HMarkerEstimator; a nested target (an [inner] table)
// gets the NestedEstimator of its family (vision/nested/nested_factory.h).
//
// Settings come from the daemon config's estimator sections ([moire], [hmarker]); absent sections
// mean defaults. Free functions; reentrant.
#include <memory>
#include <string>

#include "config/toml_reader.h"
#include "geometry/camera_file.h"
#include "geometry/pose.h"
#include "targets/target_file.h"
#include "vision/hmarker/hmarker_settings.h"
#include "vision/moire/moire_settings.h"
#include "vision/nested/nested_settings.h"
#include "vision/pose_estimator.h"

namespace deckhand::replay {

struct EstimatorSettings {
  moire::MoireSettings moire;
  hmarker::HMarkerSettings hmarker;
  nested::NestedConfig nested;  // [nested]: a nested target's handover (issue 20)
};

// Reads the estimator sections of a daemon config and leaves the rest to its reader: call
// before read_daemon_config(root), which then sees those sections as read.
EstimatorSettings read_estimator_settings(TableReader& root);

// Throws std::invalid_argument naming the target when no estimator handles it.
std::unique_ptr<PoseEstimator> make_estimator(
    const CameraFile& camera, const TargetFile& target, const EstimatorSettings& settings,
    const CameraMount& mount = CameraMount::spec_default());

}  // namespace deckhand::replay
