#pragma once
// The renderers' tabulated rays: for each sub-pixel of a camera at supersampling S, its
// undistorted normalised coordinates (CameraModel::undistort_pixel, the exact inverse of the
// distortion). Building a table costs ~0.1 s, so the renderers of one camera share it (tests
// and simulators make many renderers); S = 1 gives the pixel centres, which the loop renderer
// (loop_renderer.h) uses.
//
// Thread-safe (a lock guards the cache; construction time only).
#include <memory>
#include <vector>

#include "geometry/camera_model.h"
#include "render/shaders.h"

namespace deckhand::render {

// (W·S) × (H·S) rays, row-major; NaN where the distortion has no inverse.
std::shared_ptr<const std::vector<Ray>> shared_ray_table(const CameraModel& cam, int S);

}  // namespace deckhand::render
