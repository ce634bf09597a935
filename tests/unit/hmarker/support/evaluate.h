#pragma once
// Accuracy bookkeeping shared by the accuracy test and the table generator: errors of the body
// pose in T against the renderer's truth, with the H's half-turn symmetry (SPEC §4) taken into
// account — the truth twin at yaw + 180° is used when the estimate chose that labelling.
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "vision/pose_estimator.h"

namespace deckhand::hmarker::test {

struct PoseError {
  double x_m, y_m, z_m, roll_rad, pitch_rad, yaw_rad;
  bool twin;  // compared with the truth rotated by a half turn
};

PoseError pose_error(const Pose& estimate, const Pose& truth);

struct AccuracyStats {
  int frames = 0, detected = 0;
  std::vector<PoseError> errors;
  void add(const VisionMeasurement& m, const Pose& truth);
  double detection_rate() const { return frames ? double(detected) / frames : 0; }
  // Root mean square of one component over the detected frames (0..5: x y z roll pitch yaw).
  double rmse(int component) const;
};

}  // namespace deckhand::hmarker::test
