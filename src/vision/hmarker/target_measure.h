#pragma once
// `deckhand target measure`: a target file from one near-nadir photo of the user's own H
// marker (issue 19). The user gives the H's length (a tape measure; it sets the scale — a photo
// cannot tell a distance from a size); the rest is measured on the photo:
//
//  1. for both polarities, the scale-free contour stage (h_contour.h) with a generic H (ICAO
//     proportions) and wide fill bounds finds H-shaped regions;
//  2. for each, the proportions are fitted with the pose (h_shape_fit.h) under a weak prior
//     around the generic H and a near-nadir prior on the tilt (the H's aspect and a tilt are
//     otherwise confounded in one view);
//  3. the ring, if any, is measured along rays from the H's centre (fit_ring);
//  4. the detector itself, built from the measured file, must then find the H on the same photo
//     (the joint edge refinement and verification of every frame): its edge residual is the
//     fit residual reported, and the best verified candidate wins.
//
// Free function; allocates (command-line use only).
#include <string>

#include "core/image.h"
#include "geometry/camera_model.h"
#include "targets/target_file.h"

namespace deckhand::hmarker {

struct MeasuredTarget {
  bool ok = false;
  std::string why;  // when not ok
  HMarkerTarget target;
  bool ring = false;
  double h_px = 0;           // the H's length in the photo
  double tilt_deg = 0;       // the plane's tilt to the optical axis
  double corner_rms_px = 0;  // the 12 corners against the measured model
  double edge_sigma_px = 0;  // joint edge refinement residual with the measured file
  int edge_inliers = 0, edge_samples = 0;
  double distance_m = 0;  // camera to the H's centre, for the given length
};

MeasuredTarget measure_target(const ImageView& grey, const CameraModel& camera, double length_m);

// The target file for `m` (TOML, numbers in shortest round-trip form, rounded to 0.1 mm), with
// a header saying how it was measured.
std::string measured_target_text(const MeasuredTarget& m, const std::string& photo,
                                 const std::string& camera_path);

}  // namespace deckhand::hmarker
