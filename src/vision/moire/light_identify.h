#pragma once
// Labels detected lights A–E (paper §II: "the off-corner red light used to determine the
// orientation of the target").
//
// B, C, D, E are the board's corners and A sits on edge BC next to B, so in any view from above
// A, B, C are the one collinear triple, A is its middle point, B its end nearer A, and the
// corner quadrilateral B→C→D→E winds positively in image coordinates (x right, y down) — a
// mirror-image candidate is rejected. Only the light centroids are undistorted (the image is
// not). With more blobs than lights the best-scoring set of five wins; with four, the labels
// are carried over from the previous frame by nearest prediction, or (with no history) read
// from the A-B-C line when it is complete.
//
// Value types and free functions; reentrant.
#include <array>
#include <span>

#include "geometry/camera_model.h"
#include "targets/target_file.h"
#include "vision/moire/light_detector.h"

namespace deckhand::moire {

inline constexpr int kLightCount = 5;  // index 0..4 = A..E

struct IdentifiedLights {
  std::array<Vec2, kLightCount> pixel{};       // distorted pixel centroids
  std::array<Vec2, kLightCount> normalized{};  // undistorted normalised coordinates
  std::array<bool, kLightCount> present{};
  std::array<int, kLightCount> blob_index{{-1, -1, -1, -1, -1}};
  int count = 0;
  bool from_history = false;  // labels were carried over from the previous frame
  double collinearity = 0;    // A's distance from line BC / |BC| (0 = perfect)
  double fit_rms_n = 0;       // homography residual of the five, normalised units
};

struct IdentifySettings {
  double max_collinearity = 0.06;  // A off line BC, relative to |BC|
  double gate_px = 40.0;  // 4-light continuity: max distance from the prediction (the estimator
                          // sets it to the motion bound of its history, history_prior.h)
  double max_fit_rms_px = 6.0;      // five lights vs the homography of the layout
  double max_inconsistency = 0.25;  // of that homography with a calibrated camera
};

// `layout_m` is the lights' positions on the target (A..E); a candidate set of five must fit
// a homography to it. `previous` (optional) holds last frame's lights with their pixel
// positions. Returns false when no labelling is consistent.
bool identify_lights(std::span<const LightBlob> blobs, const CameraModel& camera,
                     const std::array<Vec2, kLightCount>& layout_m,
                     const IdentifiedLights* previous, const IdentifySettings& settings,
                     IdentifiedLights* out);

// The target's light layout in A..E order.
std::array<Vec2, kLightCount> light_layout(const MoireTarget& target);

}  // namespace deckhand::moire
