#pragma once
// The range camera's measurement per depth frame, as `deckhand replay --depth` and the daemon's
// dh-depth thread run it (docs/tof.md): the region and the paint mask come from the newest marker
// pose the main camera measured; once that pose is older than `marker_max_age_ns` (the H lost,
// too close to the deck or out of view) the region is a centred window, and the paint mask
// follows a predicted pose: x, y and yaw of the last marker pose with the height, roll and pitch
// of the last plane, so the paint stays left out while the vehicle sinks onto the deck.
//
// Thread-bound; the constructor sizes everything, measure() does not allocate, lock or block.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "geometry/depth_camera.h"
#include "geometry/pose.h"
#include "targets/target_file.h"
#include "vision/tof/deck_plane.h"
#include "vision/tof/depth_roi.h"

namespace deckhand::tof {

struct DeckTrackerSettings {
  DeckPlaneSettings fit;
  double roi_margin_px = -2.0;  // the marker region shrunk off the deck's edge
  // The paint mask widened by the marker pose's σ, its age and the mixed pixels at the paint's
  // edges (depth_roi.h); the fit's robust weights take what gets past it.
  PaintMarginSettings paint;
  // The marker pose's σ when set_marker_pose() is given none (the H estimator's typical figures).
  MarkerPoseSigma default_marker_sigma{0.003, 0.003, 0.1 * kPi / 180.0, 0.5 * kPi / 180.0};
  double window_fraction = 0.6;                  // the centred window once the marker is lost
  std::int64_t marker_max_age_ns = 100'000'000;  // a marker pose older than this is "lost"
};

enum class RoiSource : std::uint8_t {
  kMarker,  // around the marker, from a fresh pose
  kWindow,  // the centred window (no fresh marker pose)
};
std::string_view to_string(RoiSource s) noexcept;

struct DeckMeasurement {
  std::int64_t t_ns = 0;  // the depth frame's capture time
  DeckPlane plane;
  RoiSource roi = RoiSource::kWindow;
  bool paint_masked = false;
  double paint_margin_m = 0.0;  // how far the mask was widened (when paint_masked)
};

class DeckTracker {
 public:
  // `marker`: the H painted on the deck (its region and paint); nullopt: no marker, the window
  // only and no paint mask.
  DeckTracker(const DepthCamera& depth, const CameraMount& mount,
              std::optional<HMarkerTarget> marker, const DeckTrackerSettings& settings = {});

  // The newest marker pose (T ← B), its capture time and its covariance (x, y, z [m²], roll,
  // pitch, yaw [rad²], the VisionMeasurement's); without one, settings.default_marker_sigma.
  void set_marker_pose(const Pose& target_from_body, std::int64_t t_ns) noexcept;
  void set_marker_pose(const Pose& target_from_body, std::int64_t t_ns,
                       const Eigen::Matrix<double, 6, 6>& covariance) noexcept;
  // One depth frame: width × height little-endian 16-bit counts (DepthCamera::frame_bytes()).
  // A frame of another size is reported as kBadFrame.
  DeckMeasurement measure(std::span<const std::uint8_t> frame, std::int64_t t_ns) noexcept;

  const DepthCamera& camera() const noexcept { return depth_; }

 private:
  DepthCamera depth_;
  CameraMount mount_;
  std::optional<HMarkerTarget> marker_;
  DeckTrackerSettings settings_;
  DeckPlaneFitter fitter_;
  std::vector<std::uint16_t> counts_;
  std::optional<Pose> marker_pose_;
  std::int64_t marker_t_ns_ = 0;
  MarkerPoseSigma marker_sigma_;
  std::optional<Pose> paint_pose_;  // the marker pose, then updated by the planes
};

}  // namespace deckhand::tof
