#pragma once
// The deck plane from one time-of-flight depth frame (issue 11, Lin et al.'s "dual vision" range
// camera; issue 18: paint and anything else off the plane must not bias it, and its σ must cover
// its error). The valid depths inside a region of interest become points in the depth camera's
// frame D; RANSAC on a random subset (MSAC scores, each new best hypothesis refined on its
// subset inliers) finds the dominant plane, weighted total least squares over every point within
// the noise band refines it, and robust weights leave out coherent offsets the band cannot see —
// paint a wrong or stale mask let through, a strap on the deck: a neighbourhood whose mean
// residual is many σ off. Output: the distance along D's optical axis to the plane, and — through
// the extrinsic and the camera mount — the body's roll and pitch relative to the deck and the
// body's height above it, with a covariance from the information matrix, scaled by χ²/dof and
// widened per output to the cluster-robust (blocks of pixels) covariance where that is larger. A
// fit whose residuals contradict the noise model is refused, not reported.
//
// Thread-bound (owns its buffers and its random stream). The constructor sizes everything for
// the camera's full frame; fit() does not allocate, lock or block.
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "geometry/depth_camera.h"
#include "geometry/pose.h"
#include "vision/tof/depth_roi.h"

namespace deckhand::tof {

struct DeckPlaneSettings {
  int ransac_subset = 384;  // points the hypotheses are scored on
  int ransac_iterations = 48;
  double inlier_sigmas = 3.0;        // inlier band: ± this many σ(d) (plus one count)
  int min_points = 40;               // valid points needed in the region
  double min_inlier_fraction = 0.5;  // of the region's valid points, after refinement
  int refine_passes = 3;
  // A plane through a thin strip of points, or too few or too noisy ones, is not a measurement of
  // the tilt: refused when its 1σ roll or pitch exceeds this (4σ = 1°: with an honest σ no plane
  // reported is a degree off).
  double max_tilt_sigma_rad = 0.25 * kPi / 180.0;
  // ... and when the inliers' spread along their narrower in-plane axis is under this many
  // residual RMS (a strip of points: the tilt about its long axis is undetermined).
  double min_spread_to_rms = 3.0;
  // Robust weights against what is off the plane by less than the inlier band (paint the mask
  // let through, a strap on the deck): a point whose neighbourhood — the inliers within
  // `coherent_radius_px` in the image — has a mean normalised residual beyond
  // `coherent_sigmas` / √(its count) is part of a coherent offset, not noise, and is left out;
  // `coherent_passes` rounds of flag and refit (0: off).
  int coherent_radius_px = 2;
  double coherent_sigmas = 3.5;
  int coherent_passes = 3;
  // σ covers what the noise model does not: per output, the larger of the model's σ (scaled by
  // χ²/dof when above 1) and the cluster-robust one over blocks of `block_px` × `block_px`
  // pixels (an offset shared by neighbouring pixels moves the plane more than independent noise
  // would).
  int block_px = 8;
  // Integrity: a fit whose residuals are far from what the noise model says — σ widened more
  // than this factor (in variance), or more than this fraction of the inliers left out as
  // coherent offsets — is no measurement of the deck (a paint mask in the wrong place, clutter
  // across the view): refused (kInconsistent) rather than reported with a σ that only guesses.
  double max_sigma_scale = 3.0;
  double max_coherent_fraction = 0.3;
  std::uint64_t seed = 1;
};

enum class DeckPlaneStatus : std::uint8_t {
  kOk,
  kBadFrame,      // wrong frame size
  kTooFewPoints,  // not enough valid depths in the region
  kNoConsensus,   // no plane holds enough of them, it faces away, or its tilt is ill-determined
  kInconsistent,  // a plane, but its residuals contradict the noise model (DeckPlaneSettings)
};
std::string_view to_string(DeckPlaneStatus s) noexcept;

struct DeckPlane {
  DeckPlaneStatus status = DeckPlaneStatus::kTooFewPoints;
  // n·x = d in D; n is a unit vector pointing away from the camera (into the deck), d > 0.
  Vec3 normal_D = Vec3::UnitZ();
  double distance_D_m = 0.0;
  double range_along_axis_m = 0.0;  // from D's centre along its optical axis to the plane
  double sigma_range_m = 0.0;
  // The body relative to the deck: roll and pitch as in R_TB's ZYX angles (SPEC §1) and the
  // height of B's origin above the plane; covariance of (height, roll, pitch) [m², rad²].
  double height_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  Mat3 covariance = Mat3::Identity();
  int roi_pixels = 0;    // pixels in the region
  int valid_points = 0;  // ... with a valid depth
  int inliers = 0;
  int coherent_outliers = 0;  // points left out by the robust weights (coherent offsets)
  double rms_m = 0.0;         // of the inliers' distances to the plane
  // The covariance's scale over the information matrix: max(1, χ²/dof, block χ²/dof).
  double sigma_scale = 1.0;

  bool ok() const noexcept { return status == DeckPlaneStatus::kOk; }
};

class DeckPlaneFitter {
 public:
  // `mount`: the main camera in B (the depth camera sits at depth.main_from_depth in it).
  DeckPlaneFitter(const DepthCamera& depth, const CameraMount& mount,
                  const DeckPlaneSettings& settings = {});
  ~DeckPlaneFitter();
  DeckPlaneFitter(const DeckPlaneFitter&) = delete;
  DeckPlaneFitter& operator=(const DeckPlaneFitter&) = delete;

  // `frame`: width × height counts (DepthCamera layout); `paint` (optional) leaves the marker's
  // paint out. Bad frames give a status, never throw.
  DeckPlane fit(std::span<const std::uint16_t> frame, const DepthRoi& roi,
                const PaintMask* paint = nullptr);

  const DepthCamera& camera() const noexcept { return depth_; }

 private:
  struct Buffers;
  DepthCamera depth_;
  Pose body_from_depth_;
  DeckPlaneSettings settings_;
  std::unique_ptr<Buffers> buf_;
  std::uint64_t rng_;
};

}  // namespace deckhand::tof
