#pragma once
// HMarkerEstimator: the PoseEstimator for "H" landing markers (target kind "h-marker").
//
// Per frame: luma view → detector (segments, cascade, identification, PnP, joint edge
// refinement, verification; or the corners-only baseline in mode "corners") → body pose in T
// through the camera mount → yaw's half-turn ambiguity (SPEC §4): the H looks the same after a
// half turn about z_T, so each measurement has a twin at yaw + 180°. The estimator keeps the one
// closest to its previous output when that is recent (continuity), else the one closest to the
// yaw predicted from the IMU heading (set_attitude_hint: the IMU's yaw change since the last
// fix, or its absolute yaw minus the configured deck heading), else the one with yaw in
// (−90°, 90°]. Flags say which: kFlagYawFromContinuity / kFlagYawFromImu, and
// kFlagYawAmbiguous while the chain was never anchored to an absolute reference.
//
// With attitude_gate = "affine" (Lin et al. eq. 9), a view whose vertex pattern is undeformed
// (scalings and shears below Δ1, Δ2) reports zero relative roll/pitch (4-DoF) instead of PnP's.
//
// Thread model: thread-bound to the vision thread; process() allocates nothing (everything is
// sized at construction); set_attitude_hint() must be called from the same thread.
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "core/log.h"
#include "geometry/camera_file.h"
#include "vision/hmarker/corner_baseline.h"
#include "vision/hmarker/hmarker_detector.h"
#include "vision/hmarker/hmarker_settings.h"
#include "vision/pose_estimator.h"

namespace deckhand::hmarker {

enum class YawSource : std::uint8_t { kUnresolved, kContinuity, kImu };

// Extra CSV columns (extra_column_names()).
enum HExtra : std::size_t {
  kExPath,
  kExYawSource,
  kExThreshold,
  kExBimodal,
  kExSegments,
  kExClusters,
  kExCascadeRois,
  kExInliersH,
  kExAttemptedH,
  kExInliersRing,
  kExAttemptedRing,
  kExEdges,
  kExSigma,
  kExContrast,
  kExAffineW,
  kExAffineH,
  kExAffineA,
  kExAffineB,
  kExLinesSeen,
  kExRange,
  kExReject,
  kExChoice,
  kExCount
};

struct HMarkerStats {
  std::uint64_t frames = 0, found = 0;
  std::uint64_t bad_frames = 0;  // wrong size / format / empty: rejected, counted, logged
  std::uint64_t tracking = 0, cascade = 0, full_frame = 0;
};

class HMarkerEstimator final : public PoseEstimator {
 public:
  HMarkerEstimator(const CameraFile& camera, const HMarkerTarget& target,
                   const HMarkerSettings& settings = {},
                   const CameraMount& mount = CameraMount::spec_default());

  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override;
  void reset() override;
  std::span<const std::string_view> extra_column_names() const override;
  std::span<const std::string_view> stage_names() const override;
  std::string_view name() const override { return "h-marker"; }
  void set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) override;

  // Optional: a real-time log channel owned by the caller's LogDrain (bad frames, losses).
  void set_log_channel(LogChannel* channel) noexcept { log_ = channel; }
  const HMarkerStats& stats() const noexcept { return stats_; }
  const Detection& last_detection() const noexcept { return detector_->last(); }
  const HMarkerSettings& settings() const noexcept { return settings_; }

 private:
  bool measure(const ImageView& grey, VisionMeasurement& m, PlanarPose& pose_CT);
  void resolve_yaw(VisionMeasurement& m, std::int64_t t_ns);
  void fill_covariance(VisionMeasurement& m, const PlanarPose& pose_CT, const Mat6& info,
                       double sigma_px);
  Pose body_from_camera_pose(const PlanarPose& pose_CT) const;

  CameraModel camera_;
  HModel model_;
  HMarkerSettings settings_;
  CameraMount mount_;
  std::unique_ptr<HMarkerDetector> detector_;
  std::unique_ptr<CornerBaseline> baseline_;
  Plane<std::uint8_t> luma_;
  LogChannel* log_ = nullptr;
  HMarkerStats stats_;

  // Tracking and yaw state.
  bool have_prev_ = false;
  PlanarPose prev_pose_CT_;
  std::int64_t prev_t_ns_ = 0;
  double prev_yaw_rad_ = 0;
  bool yaw_anchored_ = false;
  // IMU hint.
  bool have_hint_ = false;
  EulerZyx hint_;
  std::int64_t hint_t_ns_ = 0;
  double imu_yaw_at_prev_ = 0;  // IMU yaw when prev_yaw_rad_ was measured
  bool imu_at_prev_valid_ = false;
};

std::unique_ptr<PoseEstimator> make_h_marker_estimator(
    const CameraFile& camera, const HMarkerTarget& target, const HMarkerSettings& settings = {},
    const CameraMount& mount = CameraMount::spec_default());

}  // namespace deckhand::hmarker
