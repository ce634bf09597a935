#pragma once
// What of last frame's state a frame may use (issue 18: "history is a prior with a stated
// validity, never an override").
//
// Every piece of history the moiré estimator carries feeds one decision, and each decision has
// a margin: the light search region must still contain every light; the 4-light labels carried
// by nearest prediction need each light to have moved less than half the distance to its
// nearest neighbour in the image; the fine principal-point wrap carried by continuity needs the
// tilt to have changed by less than a quarter fringe (π/2 of fine phase, leaving π/2 for the
// noise); the paper's eq. 10 unwrapper needs the camera to have moved less than 0.4 of a fine
// fringe; the 4-light planar branch chosen by continuity needs the motion to be under half the
// distance between the two branches. From the time since the last good frame and the motion
// bounds (max speed, max angular rate: vision/motion_bounds.h), each margin is checked against
// the worst motion possible; a decision whose margin is not met is taken from the frame alone,
// and when even the search region would cover the whole image the history is dropped
// (kFlagHistoryDropped) and the frame is a first frame.
//
// Free functions and value types; reentrant; no allocation.
#include <array>
#include <cstdint>

#include "geometry/camera_model.h"
#include "vision/moire/light_detector.h"
#include "vision/moire/light_identify.h"
#include "vision/moire/planar_pose.h"
#include "vision/motion_bounds.h"

namespace deckhand::moire {

struct HistoryPrior {
  bool had_history = false;  // a previous good frame exists
  bool usable = false;       // the history is inside its validity at all (else a first frame)
  bool labels = false;       // 4-light labels by nearest prediction
  bool fine_wrap = false;    // fine principal-point wrap by continuity
  bool eq10 = false;         // the paper's eq. 10 unwrapper's prediction
  double dt_s = 0;
  double max_translation_m = 0;
  double max_rotation_rad = 0;
  double motion_px = 0;  // bound on any light's image motion since the last good frame
  PixelRect roi;         // light search region (valid when usable)
};

struct HistoryInputs {
  const IdentifiedLights* last_lights = nullptr;
  CameraPoseCT last_camera;
  std::int64_t last_t_ns = 0;
  std::array<Vec2, kLightCount> layout{};
  double fine_wavelength_m = 0.001;  // the finest window (fine wrap and eq. 10 margins)
  double gap_m = 0.012;
  double index = 1.49;
  double roi_margin_px = 24.0;  // the configured floor of the search margin
  double roi_margin_frac = 0.35;
};

HistoryPrior assess_history(const HistoryInputs& in, const MotionBounds& bounds,
                            const CameraModel& camera, std::int64_t t_ns);

// True when the motion allowed since the last frame is under half the distance between branches
// `a` and `b`: the one nearer last frame's camera is then the right one.
bool branch_within_prior(const HistoryPrior& prior, const CameraPoseCT& a, const CameraPoseCT& b);

}  // namespace deckhand::moire
