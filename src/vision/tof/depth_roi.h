#pragma once
// Which depth pixels may belong to the deck (issue 11; Lin et al. eqs. 11–16): the marker seen by
// the main camera, carried into the depth image through the extrinsic, or a fixed window when
// the marker is lost. Value types; reentrant.
#include <array>
#include <optional>

#include "geometry/depth_camera.h"
#include "geometry/pose.h"
#include "targets/target_file.h"

namespace deckhand::tof {

// A convex polygon in depth-image pixel coordinates (SPEC §2 conventions), at most kMax
// vertices in order (either orientation).
struct DepthRoi {
  static constexpr int kMax = 16;
  std::array<Vec2, kMax> vertices{};
  int count = 0;

  bool contains(double x, double y) const noexcept;
  // Pixel bounding box, clipped to a width × height image; empty when x1 < x0.
  void bounds(int width, int height, int& x0, int& y0, int& x1, int& y1) const noexcept;
  // The pixels of row y inside the polygon (the same ones contains() accepts), clipped to
  // [0, width - 1]; empty when x1 < x0. One pass over the edges per row instead of a test per
  // pixel.
  void row_span(int y, int width, int& x0, int& x1) const noexcept;

  // The centred rectangle covering `fraction` (0..1] of each image dimension.
  static DepthRoi window(int width, int height, double fraction) noexcept;
};

// The marker's paint, to be left out of the fit: a ToF camera measures the white H and ring a few
// millimetres to centimetres off the dark deck (amplitude-dependent range error), and close to
// the deck that step is as large as the view, so a plane through both is tilted. Built from a
// marker pose (the H estimator's, or the filter's prediction once the H is lost); `margin_m`
// widens every painted shape to cover that pose's error. Reentrant.
struct PaintMask {
  Pose target_from_depth;  // T ← D
  HMarkerTarget marker;
  double margin_m = 0.02;

  // Whether the point p_D (in the depth frame, on the deck) lies on the paint or its margin.
  bool covers(const Vec3& p_D) const noexcept;
};
PaintMask paint_mask(const DepthCamera& depth, const CameraMount& mount,
                     const Pose& target_from_body, const HMarkerTarget& marker,
                     double margin_m = 0.02);

// The 1σ of the marker pose that places the mask, as far as the mask is concerned.
struct MarkerPoseSigma {
  double lateral_m = 0.0;  // the larger of x and y
  double height_m = 0.0;
  double tilt_rad = 0.0;  // the larger of roll and pitch
  double yaw_rad = 0.0;
  // From a VisionMeasurement's covariance (x, y, z, roll, pitch, yaw); non-finite or negative
  // variances count as unknown (`unknown` is used for them).
  static MarkerPoseSigma from_covariance(const Eigen::Matrix<double, 6, 6>& c,
                                         const MarkerPoseSigma& unknown) noexcept;
};

// How far the paint mask is widened beyond the painted shapes (issue 18): the marker pose that
// places it is off by its σ and may be stale, and the pixels at the paint's edges mix paint and
// deck. margin = base + footprint_px pixel footprints at the marker's range + pose_sigmas × the
// deck displacement the pose's σ allows (lateral, tilt × range, yaw × the ring's radius,
// height × the view's half-angle) + the motion since the pose at stale_speed / stale_rate,
// capped at max_m. What gets past it is left to the fit's robust weights.
struct PaintMarginSettings {
  double base_m = 0.005;
  double footprint_px = 1.0;
  double pose_sigmas = 2.5;
  double stale_speed_m_s = 0.25;
  double stale_rate_rad_s = 0.1;  // ~6°/s
  double max_m = 0.05;
};
double paint_margin_m(const DepthCamera& depth, const CameraMount& mount,
                      const Pose& target_from_body, const HMarkerTarget& marker,
                      const MarkerPoseSigma& sigma, double age_s,
                      const PaintMarginSettings& settings) noexcept;

// The deck region around the marker: the circle of the H-1 ring's outer radius (or the circle
// through the H's corners when the target has no ring), scaled by `radius_scale`, projected into
// the depth image from the marker pose `target_from_body` (the main camera's estimate), the
// mount of the main camera in B and the depth camera's extrinsic; then grown by margin_px
// (negative shrinks, to stay clear of the deck's edge). nullopt if any of it is behind the depth
// camera.
std::optional<DepthRoi> roi_from_marker(const DepthCamera& depth, const CameraMount& mount,
                                        const Pose& target_from_body, const HMarkerTarget& marker,
                                        double radius_scale = 1.0, double margin_px = 0.0);

}  // namespace deckhand::tof
