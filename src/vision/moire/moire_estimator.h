#pragma once
// The moiré pose estimator (issue 4; Tournier, Valenti, How & Feron): one YUYV or RGB24 frame
// of the MT-1 target in, the body pose in T out.
//
//   lights   find the red lights (full frame, or last frame's region when tracking)
//   pose     label A–E, undistort them, planar PnP; the paper's eq. 1 altitude and eq. 17 yaw
//   sample   locate the four grating windows from that pose and sample them (fixed point)
//   dft      single-point DFT per window (Q15 twiddles, integer sums, CORDIC)
//   attitude unwrap (lights → coarse → fine, checked against last frame), pitch/roll from
//            the phase at the principal point, then yaw and position from the lights with the
//            optical axis held where the fringes put it
//
// In lights-only mode the PnP pose is the output (the baseline the moiré must beat).
//
// Integrity (issue 18, docs/moire.md): every piece of history is used only inside its validity
// (history_prior.h, the [moire] motion bounds), else the frame is a first frame; the moiré pose
// is cross-checked against the lights-only PnP pose of the same frame, each with its σ from the
// frame's measured noise (pose_covariance.h), and a disagreement beyond 4σ is re-solved from the
// frame (no history; fine wraps from the lights) or the frame is lost — never a confident ok.
//
// Thread model: thread-bound to the vision thread (PoseEstimator). The constructor allocates
// every buffer; process() does not allocate, lock or block.
#include <array>
#include <memory>
#include <span>
#include <string_view>

#include "geometry/camera_file.h"
#include "targets/target_file.h"
#include "vision/moire/history_prior.h"
#include "vision/moire/light_detector.h"
#include "vision/moire/light_identify.h"
#include "vision/moire/moire_attitude.h"
#include "vision/moire/moire_settings.h"
#include "vision/moire/planar_pose.h"
#include "vision/moire/pose_covariance.h"
#include "vision/moire/unwrap.h"
#include "vision/moire/window_phase.h"
#include "vision/moire/window_sampler.h"
#include "vision/pose_estimator.h"

namespace deckhand::moire {

// Window order used everywhere: FX, CX, FY, CY.
inline constexpr int kWindowCount = 4;
inline constexpr int kFx = 0, kCx = 1, kFy = 2, kCy = 3;
inline constexpr std::array<const char*, kWindowCount> kWindowNames{"FX", "CX", "FY", "CY"};

// Flags beyond the shared VisionFlag bits (CSV column `flags`; docs/replay.md).
enum MoireFlag : std::uint32_t {
  kMoireFlagCoarseAttitude = 1u << 16,       // an axis' attitude came from its coarse window
  kMoireFlagLightsAttitude = 1u << 17,       // an axis had no usable window: lights gave its tilt
  kMoireFlagSaturated = 1u << 18,            // clipped segments were dropped
  kMoireFlagOccluded = 1u << 19,             // outlier segments were dropped
  kMoireFlagCoarseWrapUncertain = 1u << 20,  // coarse phase near ±π of the lights' prediction
  kMoireFlagFullSearch = 1u << 21,           // tracking region failed; full frame searched again
  kMoireFlagAmbiguousLights = 1u << 22,      // four lights fit two poses; fringes/continuity chose
  kMoireFlagTiltFromImu = 1u << 23,          // the coarse wraps' tilt prior included the IMU's
};

// Where each axis' tilt came from (extra columns att_x_src / att_y_src).
enum class AttitudeSource : std::uint8_t { kLights = 0, kCoarse = 1, kFine = 2 };
// Which initial estimate seeded the moiré stage (extra column init_source).
enum class InitSource : std::uint8_t { kPlanarPnp = 1, kPaperEq1Eq17 = 2 };

class MoireEstimator final : public PoseEstimator {
 public:
  MoireEstimator(const CameraModel& camera, const SensorModel& sensor, const MoireTarget& target,
                 const CameraMount& mount, const MoireSettings& settings);
  ~MoireEstimator() override;
  MoireEstimator(const MoireEstimator&) = delete;
  MoireEstimator& operator=(const MoireEstimator&) = delete;

  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override;
  void reset() override;
  std::span<const std::string_view> extra_column_names() const override;
  std::span<const std::string_view> stage_names() const override;
  std::string_view name() const override { return "moire"; }
  // The IMU's own attitude (roll/pitch gravity-referenced; yaw unused) at t_ns: a second tilt
  // prior for the coarse wraps beside the lights' (MoireSettings::imu_tilt_sigma_rad).
  void set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) override;
  bool wants_attitude_hint() const override;

  // Intermediate results of the last process() call, for tests and tools.
  struct Detail {
    int blob_count = 0;
    std::array<LightBlob, LightDetector::kMaxBlobs> blobs{};
    IdentifiedLights lights;
    PnpResult pnp;
    double altitude_eq1_m = 0;
    double yaw_eq17_rad = 0;
    std::array<WindowPlan, kWindowCount> plans{};
    std::array<SegmentSums, kWindowCount> sums{};
    std::array<WindowPhase, kWindowCount> phases{};
    std::array<ModelPoints, kWindowCount> model{};
    std::array<int, 2> fine_wrap{};  // 2π steps added to the fine offsets (x, y)
    std::array<double, 2> principal_phase{};
    std::array<AttitudeSource, 2> source{};
    // The paper's eq. 10 unwrapping (x, y): wrapped fine start phase and its n.
    std::array<double, 2> paper_fine_phase{};
    std::array<int, 2> paper_fine_wrap{};
    std::array<bool, 2> paper_valid{};
    CameraPoseCT camera;  // final camera pose
    // Integrity (issue 18): whether a decision came from history, the two poses' covariances
    // (body x, y, z, roll, pitch, yaw; m², rad²) and their cross-check.
    HistoryPrior prior;  // what of the history this frame could use
    bool used_history = false;
    bool branch_from_fringes = false;  // the fringes chose the 4-light planar branch
    Mat6 cov_pnp{};
    Mat6 cov_moire{};
    CrossCheck check;
    bool ok = false;
  };
  const Detail& detail() const noexcept;
  const MoireSettings& settings() const noexcept;
  const CameraModel& camera() const noexcept;
  const std::array<WindowOptics, kWindowCount>& optics() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// Extra column indices (VisionMeasurement::extra), in extra_column_names() order.
enum MoireColumn : int {
  kColLights = 0,
  kColInitSource,
  kColAttXSource,
  kColAttYSource,
  kColPhaseFx,
  kColWrapFx,
  kColPhaseCx,
  kColWrapCx,
  kColPhaseFy,
  kColWrapFy,
  kColPhaseCy,
  kColWrapCy,
  kColPhasePx,
  kColPhasePy,
  kColZEq1,
  kColYawEq17,
  kColXEq10,
  kColYEq10,
  kColPnpX,
  kColPnpY,
  kColPnpZ,
  kColPnpRoll,
  kColPnpPitch,
  kColPnpYaw,
  kColLightRms,
  kColCrossCheck,  // the cross-check's worst |moiré − PnP| / combined σ over the six axes
  kColCount
};

}  // namespace deckhand::moire
