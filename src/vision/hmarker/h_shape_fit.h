#pragma once
// The user's measurements as a prior, not a law (issue 19): a target file whose proportions
// are off by a few per cent (the normal case: one photo, a tape measure) puts the H's edges
// pixels off the paint on a large H, and the joint edge refinement then rejects the real H.
//
// fit_h_shape(): from the 12 vertices of a candidate (undistorted normalised), the pose and
// the H's proportions together — the width W, the stroke s and the crossbar C relative to the
// length L, which stays the file's (it fixes the scale: a distance cannot be told from a size) —
// by Gauss–Newton on the reprojection error with a log-normal prior on each proportion around
// the file's value (σ `prior_share`): a large H measures its shape, a small one keeps the
// file's. The fit's residual says whether the model then fits.
//
// fit_ring(): given the H's pose, the ring's two edge radii measured along rays from the H's
// centre (the image sampled on the target plane, the paint's polarity): the median over the
// rays that see both edges. No ring where the file describes one → the caller drops it
// (kFlagRingDropped); a ring found at other radii → the model takes the measured ones.
//
// Reentrant; no allocation.
#include <array>

#include "core/image.h"
#include "geometry/camera_model.h"
#include "vision/hmarker/h_model.h"
#include "vision/hmarker/planar_pnp.h"

namespace deckhand::hmarker {

struct ShapeFitParams {
  bool enabled = true;
  double prior_share = 0.08;     // 1σ of each proportion's prior, relative to the file's
  double corner_sigma_px = 0.7;  // 1σ of a corner, pixels (weights the prior against the data)
  double max_change = 0.25;      // proportions beyond ±25 % of the file's: not this marker
  int iterations = 8;
  double min_size_px = 60;  // the H's length in the frame below which the file's shape is kept
  // > 0: a prior on the plane's tilt to the optical axis (1σ, degrees) — a near-nadir photo
  // (`deckhand target measure`), where the H's aspect and the tilt are otherwise confounded.
  double tilt_prior_deg = 0;
};

struct ShapeFit {
  bool ok = false;
  HModel model;  // the file's model with the fitted proportions
  PlanarPose pose;
  double rms_px = 0;       // corner reprojection RMS after the fit, pixels
  double rms_file_px = 0;  // ... with the file's proportions (pose-only fit)
  // Fitted / file − 1: width, stroke, crossbar (and the ring's outer radius and width when
  // fit_ring measured them; NaN otherwise).
  std::array<double, 5> error{};
};

// `fx` converts normalised residuals to pixels. `initial` is the PnP pose from the same points.
ShapeFit fit_h_shape(const HModel& file, const std::array<Vec2, 12>& vertices_n,
                     const PlanarPose& initial, double fx, const ShapeFitParams& params);

// An HModel with other proportions (length and polarity kept); ring radii ≤ 0 remove the ring.
HModel with_proportions(const HModel& m, double width_m, double stroke_m, double crossbar_m,
                        double ring_outer_m, double ring_width_m);

struct RingFit {
  bool found = false;
  double outer_m = 0, inner_m = 0;
  int rays = 0, rays_seen = 0;  // rays in view / rays that saw both ring edges
};

// The ring around the H whose pose is `pose` (C ← T), searched between `r_lo` and `r_hi`
// (metres on the plane) on `grey` seen by `camera`.
RingFit fit_ring(const ImageView& grey, const CameraModel& camera, const HModel& model,
                 const PlanarPose& pose, double r_lo, double r_hi);

}  // namespace deckhand::hmarker
