#pragma once
// Calibration frames from the renderer for the cascade calibration (cascade_calibration.h):
// per altitude of a grid, several frames with a random deck tilt, any yaw, a lateral offset
// that keeps the whole H in view, a random paint/deck contrast and the camera file's sensor
// (noise, PSF). The truth (the H's outline in ideal pixels, the altitude) comes with each
// frame. Its own library (deckhand_hmarker_calibration) because it needs the renderer, which the
// vision library must not depend on.
//
// The poses and scene draws use the renderer's PRNG and deterministic trigonometry, so the
// frames, and the constants fitted on them, are the same bits on every architecture.
//
// Free functions on value types; reentrant.
#include <cstdint>
#include <vector>

#include "geometry/camera_file.h"
#include "targets/target_file.h"
#include "vision/hmarker/cascade_calibration.h"

namespace deckhand::hmarker {

struct RenderGrid {
  double min_altitude_m = 0.8, max_altitude_m = 3.0;  // distance along the camera axis
  int steps = 12;                                     // altitudes, evenly spaced, ends included
  int frames_per_step = 8;
  std::uint64_t seed = 1;
  double max_tilt_deg = 15;  // deck roll and pitch, each uniform in ±this
  bool marker = true;        // false: marker-free decks (a third of them with the ring alone)
  int clutter = 0;           // random shapes on the deck per frame
};

// The grid's altitudes.
std::vector<double> grid_altitudes(const RenderGrid& grid);

// Throws ConfigError naming what is wrong: the target is not an h-marker (names the file),
// min ≥ max, steps < 3, frames < 1, altitudes outside 0.05–100 m, or an H that does not fit in
// the camera's view at the lowest altitude (names the camera file).
void validate_render_grid(const CameraFile& camera, const TargetFile& target,
                          const RenderGrid& grid);

// Renders and captures every frame of the grid (validate_render_grid first), step by step.
std::vector<CalibrationFrame> render_calibration_frames(const CameraFile& camera,
                                                        const TargetFile& target,
                                                        const RenderGrid& grid);

// The grid for held-out checks: the same altitudes and counts with a seed that no calibration
// run with a small seed uses.
RenderGrid held_out_grid(const RenderGrid& grid);

}  // namespace deckhand::hmarker
