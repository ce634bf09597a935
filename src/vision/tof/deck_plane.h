#pragma once
// The deck plane from one time-of-flight depth frame (issue 11; Lin et al.'s "dual vision"
// range camera): the valid depths inside a region of interest become points in the depth
// camera's frame D; RANSAC on a random subset finds the dominant plane, then weighted total
// least squares over every point within the noise band refines it (a few passes, re-selecting
// inliers each time). Output: the distance along D's optical axis to the plane, and — through the
// extrinsic and the camera mount — the body's roll and pitch relative to the deck and the body's
// height above it, with a covariance from the fit's information matrix (scaled up when the
// residuals are larger than the noise model says).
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
  // A plane through a thin strip of points is not a measurement of the tilt: refused when its
  // 1σ roll or pitch exceeds this.
  double max_tilt_sigma_rad = 0.035;  // 2°
  // ... and when the inliers' spread along their narrower in-plane axis is under this many
  // residual RMS (a strip of points: the tilt about its long axis is undetermined).
  double min_spread_to_rms = 3.0;
  std::uint64_t seed = 1;
};

enum class DeckPlaneStatus : std::uint8_t {
  kOk,
  kBadFrame,      // wrong frame size
  kTooFewPoints,  // not enough valid depths in the region
  kNoConsensus,   // no plane holds enough of them, it faces away, or its tilt is ill-determined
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
  double rms_m = 0.0;  // of the inliers' distances to the plane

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
