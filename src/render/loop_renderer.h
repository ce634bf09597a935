#pragma once
// The closed-loop simulator's camera path (issue 20): frames of the reference targets (and of
// H-1N, whose inner H is ink on the outer's paint) as the full renderer (renderer.h) makes them, an
// order of magnitude cheaper, so that hundreds of simulated landings fit in minutes. Replay, the
// vision tests and the benchmarks keep the full renderer; docs/render.md ("The loop renderer") says
// what differs and what it was tested on.
//
// What it does instead of supersampling, a PSF pass and a per-pixel noise generator:
//   - The image is cut into 16×16 tiles; each tile's corners are intersected with the target
//     plane. A tile whose footprint (plus the blur's reach) lies inside one region of the scene
//     is shaded pixel by pixel from plane coordinates interpolated across it, with the same
//     shading as the full renderer's interiors (textured deck and paint, the moiré windows'
//     ruling integrated analytically with the lens's low-pass, the lights' hotspots).
//   - In the other tiles each pixel's own ray is intersected, and the region boundaries are
//     shaded with their blurred coverage in closed form: the pixel aperture, the lens PSF and
//     the exposure's motion as one Gaussian in the target plane (J·(σ_psf² + 1/12)·Jᵀ + the
//     motion's box variance), and the H's rectangles, the board, the windows as separable
//     products of normal CDFs, the ring and the lights along their radius. That is the blurred
//     edge exactly for a straight edge (and a right-angled corner) under an isotropic blur.
//   - The sensor chain is the full renderer's (ADC, curve, shot + read noise σ per level,
//     8-bit, pixel format), with its Gaussian samples read from a fixed table of 2^16 at a
//     random offset per tile instead of drawn per pixel.
// Scene options it does not model (occluders, clutter, wear, glare, rain, gradients, a
// marker-free deck) are refused: supports() says whether a target can be rendered at all.
//
// Same camera, target and request → the same bytes (own generator, det_math, fixed order).
// Thread-bound; render_into() does not allocate.
#include <cstdint>
#include <memory>
#include <span>

#include "geometry/camera_file.h"
#include "render/renderer.h"
#include "targets/target_file.h"

namespace deckhand::render {

class LoopRenderer {
 public:
  static constexpr int kTile = 16;

  // The reference target kinds (MT-1, H-1 and their re-dimensioned variants) in any camera
  // with a GREY, YUYV or RGB24 format.
  static bool supports(const TargetFile& target) noexcept;

  // Throws std::invalid_argument for a target or camera it cannot render.
  LoopRenderer(const CameraFile& camera, const TargetFile& target);
  ~LoopRenderer();
  LoopRenderer(const LoopRenderer&) = delete;
  LoopRenderer& operator=(const LoopRenderer&) = delete;

  // Renders into `out` (frame_bytes()). `req.supersample` and `req.max_time_samples` are
  // ignored (coverage is analytic, motion a blur term). Throws std::invalid_argument for a
  // wrong buffer size or a scene option listed above. RenderStats: time_samples = 1,
  // saturated_values; no ground truth (the full renderer's fill_truth).
  RenderStats render_into(const RenderRequest& req, std::span<std::uint8_t> out);

  std::size_t frame_bytes() const noexcept;
  // Tiles of the last frame shaded from interpolated coordinates (the rest pixel by pixel).
  std::uint32_t interior_tiles() const noexcept;
  std::uint32_t tiles() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace deckhand::render
