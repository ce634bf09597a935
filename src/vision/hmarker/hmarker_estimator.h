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
// Ring cue (ring_cue = true, ring_cue.h): when the H detector finds nothing within
// ring_cue_max_age_s of the last verified H fix, the ring's ellipse is sought around the latest
// pose. Its fix reports kOk with kFlagRingOnly: position and roll/pitch from the ring; yaw carried
// from the last H fix — plus the IMU's yaw change since when a hint is fresh, else extrapolated
// at the rate between the last two H fixes when they were ≤ 0.25 s apart — its variance grown
// by ring_cue_yaw_drift per second of age. Never at acquisition: with no recent H fix a
// ring alone gives nothing (marker-free decks may carry a ring).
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
#include "vision/hmarker/hmarker_integrity.h"
#include "vision/hmarker/hmarker_settings.h"
#include "vision/hmarker/ring_cue.h"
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
  kExRingCoverage,  // ring cue (when it ran): share of the perimeter supported
  kExRingRms,       // ... RMS of the edge residuals, pixels
  kExRingReject,    // ... RingReject
  // Integrity (issue 18)
  kExCrossCheck,    // largest |H − vertex PnP| / combined σ over the six outputs
  kExHistory,       // HistoryUse: how the history was used
  kExDisplacement,  // largest image displacement since the prior the bounds allow, pixels
  kExWeak,          // 1: an H fix lost because its own σ exceeds max_sigma_lateral_m / _tilt
  kExCount
};

// CSV column `history`: what the frame took from the history.
enum class HistoryUse : std::uint8_t {
  kNone,          // no history (first frame, or after reset())
  kUsed,          // the prior was valid and the frame agreed with it
  kExpired,       // past its validity (time, motion bounds): dropped, a first frame
  kInconsistent,  // valid by time but contradicted by the frame: dropped, processed again
};

struct HMarkerStats {
  std::uint64_t frames = 0, found = 0;
  std::uint64_t bad_frames = 0;  // wrong size / format / empty: rejected, counted, logged
  std::uint64_t tracking = 0, cascade = 0, full_frame = 0;
  std::uint64_t ring_attempts = 0, ring_only = 0;  // ring cue tried / fixes from it (in found)
  // Integrity (issue 18): frames with kFlagHistoryDropped, kFlagCrossCheckResolved,
  // kFlagCrossCheckFailed.
  std::uint64_t history_dropped = 0, cross_check_resolved = 0, cross_check_failed = 0;
  std::uint64_t weak = 0;  // H fixes lost on their own σ (max_sigma_lateral_m, _tilt_deg)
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
  // The ring cue's last result (null when the cue is off or the target has no ring).
  const RingCueResult* last_ring() const noexcept { return ring_ ? &ring_->last() : nullptr; }
  // The last frame's vertex-only PnP (the cross-check's reference): body pose in T before the
  // half turn is resolved, and its covariance; valid false when it did not run.
  struct VertexReference {
    bool valid = false;
    Pose target_from_body;
    Mat6 covariance = Mat6::Zero();
  };
  const VertexReference& last_vertex_reference() const noexcept { return vertex_ref_; }

 private:
  bool measure(const ImageView& grey, VisionMeasurement& m, PlanarPose& pose_CT,
               const HistoryValidity* history);
  bool cross_check(VisionMeasurement& m, PlanarPose& pose_CT);
  void resolve_yaw(VisionMeasurement& m, std::int64_t t_ns, bool continuity);
  void fill_covariance(VisionMeasurement& m, const PlanarPose& pose_CT, const Mat6& info,
                       double sigma_px);
  Pose body_from_camera_pose(const PlanarPose& pose_CT) const;
  std::optional<Vec3> gravity_in_camera(std::int64_t t_ns) const;
  bool measure_ring(const ImageView& grey, VisionMeasurement& m, const HistoryValidity& latest);
  PlanarPose with_yaw(const PlanarPose& pose_CT, double yaw_rad) const;

  CameraModel camera_;
  HModel model_;
  HMarkerSettings settings_;
  CameraMount mount_;
  std::unique_ptr<HMarkerDetector> detector_;
  std::unique_ptr<CornerBaseline> baseline_;
  std::unique_ptr<RingCue> ring_;
  EdgeRefiner alt_refiner_;  // the cross-check's other IPPE branch
  HSigmaModel sigma_model_;
  VertexReference vertex_ref_;
  Plane<std::uint8_t> luma_;
  LogChannel* log_ = nullptr;
  HMarkerStats stats_;

  // Tracking and yaw state. prev_*: the last verified H fix; latest_*: the last fix of either
  // kind (H or ring), the tracking prior.
  bool have_prev_ = false;
  PlanarPose prev_pose_CT_;
  std::int64_t prev_t_ns_ = 0;
  double prev_yaw_var_ = 0;     // yaw variance of the last H fix
  bool prev_flipped_ = false;   // resolve_yaw turned the last H fix by a half turn
  bool have_yaw_rate_ = false;  // the last two H fixes were close enough for a yaw rate
  double yaw_rate_rad_s_ = 0;
  bool have_latest_ = false;
  PlanarPose latest_pose_CT_;
  PoseNoise latest_noise_;  // the latest fix's own noise (consistent_with_prior)
  PoseNoise frame_noise_;   // this frame's, set by measure() / cross_check() / measure_ring()
  std::int64_t latest_t_ns_ = 0;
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
