#pragma once
// The estimator the daemon runs on its estimator thread: IMU samples in at IMU rate, vision
// poses and range readings in whenever they arrive (late, out of order), one NavState out after
// every input. Validates every input (bad sensor data is rejected and counted, never fused),
// hides which filter runs (ekf.filter), and logs initialisation, resets and rejections through
// the thread's LogChannel.
//
// Thread-bound to the estimator thread. The constructor allocates the delayed-fusion buffers;
// nothing after it allocates, locks or blocks (tests/unit/estimation checks it).
#include <cstdint>
#include <memory>

#include "core/log.h"
#include "estimation/delayed_fusion.h"
#include "estimation/ekf_config.h"
#include "estimation/nav_state.h"
#include "estimation/samples.h"
#include "vision/pose_estimator.h"

namespace deckhand::est {

// What happened to the inputs before any filter saw them.
struct InputCounters {
  std::uint64_t imu_accepted = 0;
  std::uint64_t imu_rejected = 0;    // non-finite, beyond the sanity limits, or time not increasing
  std::uint64_t imu_gaps = 0;        // accepted, but after more than max_imu_gap_s
  std::uint64_t vision_lost = 0;     // frames without a pose (status lost): nothing to fuse
  std::uint64_t vision_invalid = 0;  // ok status but non-finite pose or covariance
  std::uint64_t range_invalid = 0;   // non-finite or non-positive time
  std::uint64_t deck_invalid = 0;    // deck plane: non-finite values or negative sigmas
  DelayStats delay;
};

enum class InputResult : std::uint8_t {
  kFused,     // fused now (possibly rewinding the filter)
  kPending,   // newer than the newest IMU sample: fused when the IMU catches up
  kTooLate,   // older than the delayed-fusion buffer
  kRejected,  // invalid input (counted)
};

class StateEstimator {
 public:
  // `log` (optional) is the estimator thread's channel; it must outlive the estimator.
  explicit StateEstimator(const EkfConfig& config, LogChannel* log = nullptr);
  ~StateEstimator();
  StateEstimator(const StateEstimator&) = delete;
  StateEstimator& operator=(const StateEstimator&) = delete;

  InputResult add_imu(const ImuSample& sample);
  InputResult add_vision(const VisionMeasurement& measurement);
  InputResult add_range(const RangeSample& sample);
  // The range camera's deck plane (vision/tof); gated like the others.
  InputResult add_deck_plane(const DeckPlaneSample& sample);

  // The newest estimate (after the last call).
  const NavState& nav() const noexcept { return nav_; }
  InputCounters input_counters() const noexcept;
  FilterKind kind() const noexcept { return config_.filter; }
  const EkfConfig& config() const noexcept { return config_; }

  // The sample the filters would use for a measurement (floors, scale), or false when the
  // measurement is unusable. Public for the replay tool's diagnostics and the tests.
  bool to_sample(const VisionMeasurement& m, VisionSample& out) const noexcept;

  struct Backend;

 private:
  void publish();

  EkfConfig config_;
  LogChannel* log_;
  std::unique_ptr<Backend> backend_;
  NavState nav_;
  InputCounters counters_;
  std::int64_t last_imu_t_ns_ = 0;
  bool have_imu_ = false;
  FusionCounters logged_;
};

}  // namespace deckhand::est
