#pragma once
// The interface every vision estimator implements (moiré, H marker, ...): one frame in, one
// measurement of the body pose in the target frame out. Replay, the daemon's vision thread and
// the simulator all drive estimators through this interface only.
//
// Thread model: an estimator instance is thread-bound to the thread that calls process()
// (the vision thread); it keeps tracking state between frames. process() must not allocate,
// lock or block (the allocation-guard tests check it) — size everything at construction.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "core/image.h"
#include "geometry/pose.h"

namespace deckhand {

enum class VisionStatus : std::uint8_t {
  kOk,    // a pose was measured from this frame
  kLost,  // no pose from this frame
};

// The kind of estimator that measured a pose. The EKF floors each kind's σ on its own terms
// ([ekf] in docs/ekf.md): the moiré's phases measure tilt and position directly, to a tenth of a
// millimetre with independent errors, the H's PnP couples them; a nested target's pose carries
// the kind of the marker that measured it.
enum class VisionSource : std::uint8_t {
  kUnspecified,  // another estimator: the EKF's general floors
  kMoire,
  kHMarker,
};

// Bits saying what degraded or how the pose was obtained (CSV column `flags`, hex).
enum VisionFlag : std::uint32_t {
  kFlagAttitudeFromVision = 1u << 0,  // roll/pitch are measured (else copied/levelled)
  kFlagYawAmbiguous = 1u << 1,        // yaw known modulo 180° only (H marker)
  kFlagYawFromContinuity = 1u << 2,   // 180° ambiguity resolved by continuity
  kFlagYawFromImu = 1u << 3,          // ... or by the IMU heading
  kFlagTracking = 1u << 4,            // searched the previous frame's region first
  kFlagPartialTarget = 1u << 5,       // part of the target out of view / occluded
  kFlagWrapDisagreement = 1u << 6,    // coarse/fine wrap disagreement detected and handled
  kFlagDegradedWindow = 1u << 7,      // a grating window unusable (occluded, saturated)
  kFlagLightMissing = 1u << 8,        // fewer than all feature lights found
  kFlagReconstructed = 1u << 9,       // occluded features reconstructed from the model
  kFlagNotBimodal = 1u << 10,         // histogram threshold fell back
  kFlagRingOnly = 1u << 11,           // H not seen: pose from its ring (yaw held, not measured)
  // Integrity (issue 18): the frame's own evidence against its history and its second solution.
  kFlagCrossCheckResolved = 1u << 12,  // in-frame cross-check disagreed; re-solved from the frame
  kFlagCrossCheckFailed = 1u << 13,    // cross-check disagreed beyond 4σ, unresolved: `lost`
  kFlagHistoryDropped = 1u << 14,      // history past its validity dropped: a first frame
  kFlagRingDropped = 1u << 15,         // described ring did not fit this image: ignored
  // Pose from a nested target's inner marker (issue 20; SPEC §8, §9). Bit 31, not 16: bits
  // 16–22 are the moiré estimator's own flags (MoireFlag, docs/replay.md), and 16 was taken.
  kFlagInnerMarker = 1u << 31,
};
// A pose with any of these has a yaw that was (or could be) 180° off: filters must not read a
// half-turn innovation as a real one.
inline constexpr std::uint32_t kYawModuloPiFlags =
    kFlagYawAmbiguous | kFlagYawFromContinuity | kFlagYawFromImu;

struct VisionMeasurement {
  static constexpr std::size_t kMaxExtra = 48;

  std::int64_t t_capture_ns = 0;
  std::uint64_t frame = 0;
  VisionStatus status = VisionStatus::kLost;
  VisionSource source = VisionSource::kUnspecified;
  std::uint32_t flags = 0;
  Pose target_from_body;  // p_TB [m], R_TB
  // 1σ² of x, y, z [m²] and roll, pitch, yaw [rad²] (the estimator's own quality figure, used
  // as measurement noise by the EKF). Only the diagonal is required.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  // Estimator-specific values for the CSV's extra columns (names from extra_column_names()).
  // NaN prints as an empty cell.
  std::array<double, kMaxExtra> extra{};
  // Per-stage processing time [ns] (names from stage_names()), for the replay summary.
  std::array<std::int64_t, 8> stage_ns{};

  bool ok() const noexcept { return status == VisionStatus::kOk; }
};

class PoseEstimator {
 public:
  virtual ~PoseEstimator() = default;
  // One frame. `frame` and `t_capture_ns` are copied into the result.
  virtual VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                                    std::int64_t t_capture_ns) = 0;
  // Forget tracking state (e.g. after a long loss or a seek in replay).
  virtual void reset() = 0;
  // Names of the extra CSV columns, in order; at most VisionMeasurement::kMaxExtra.
  virtual std::span<const std::string_view> extra_column_names() const = 0;
  // Names of the timed stages, in order; at most 8.
  virtual std::span<const std::string_view> stage_names() const = 0;
  // Short name for messages ("moire", "h-marker").
  virtual std::string_view name() const = 0;
  // Optional attitude aid: the IMU unit's own attitude (roll/pitch gravity-referenced) at t_ns.
  // The daemon and the simulator call it before process() with the IMU sample nearest the
  // frame's capture, for estimators whose wants_attitude_hint() is true; the others ignore it.
  virtual void set_attitude_hint(const EulerZyx& /*imu_attitude*/, std::int64_t /*t_ns*/) {}
  // True when the loop should hand this estimator the IMU's attitude. The moiré estimator's
  // coarse wraps use it (MoireSettings::imu_tilt_sigma_rad); the H estimator's yaw and
  // small-marker uses (SPEC §4) are unit-tested but not yet validated in closed loop on a
  // moving deck (campaign-deck), so the loop does not feed them yet (docs/ekf.md).
  virtual bool wants_attitude_hint() const { return false; }
};

// Short text for a status (CSV column `status`).
std::string_view to_string(VisionStatus s) noexcept;

}  // namespace deckhand
