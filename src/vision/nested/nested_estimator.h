#pragma once
// NestedEstimator: the PoseEstimator of a nested target (issue 20; SPEC §8 MT-1N, §9 H-1N) —
// two estimators of one family, one per marker, each with its own target model, behind one
// interface. Family-independent: it knows the markers only by their estimators, where their
// frames lie in T, their key points and their symmetry (nested_factory.h builds them).
//
// Per frame:
//   1. choose   from the last output (if at most prediction_max_age_s old) the marker the
//               handover rule prefers (nested_handover.h); without one, the outer;
//   2. run it   an estimator not run for history_max_gap_s is reset first, so a stale history
//               (a gap, frames out of order) never stands in for the frame (a stateless
//               marker is reset before every run);
//   3. check    the measured pose decides: if it says the other marker is preferred (the rule,
//               with the current choice as its state), the other runs too and its pose is
//               taken when it has one; if the first found nothing, the other runs. A marker
//               that found nothing where it was preferred is not preferred again for
//               retry_after_failure_s (it still runs as the fallback);
//   4. map      the inner marker's pose is re-expressed in T (nested_frames.h), flag
//               kFlagInnerMarker; a marker with a half-turn symmetry (the H) gets the twin
//               nearer the last output's heading unless its own yaw is anchored (IMU).
// The CSV's extra columns are the family's (both estimators have the same) followed by
// `marker` (0 outer, 1 inner), `runs` (estimators run on the frame) and `nested_dpos_m` (the
// two poses' distance when both were measured); stage times add both runs.
//
// Thread model: thread-bound to the vision thread (PoseEstimator); process() allocates nothing
// beyond what the two estimators do (nothing).
#include <array>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vision/nested/nested_handover.h"
#include "vision/pose_estimator.h"

namespace deckhand::nested {

struct NestedSettings {
  HandoverSettings handover;
  double prediction_max_age_s = 0.5;
  double history_max_gap_s = 0.5;
  // A marker that found nothing where the rule preferred it is not preferred again for this
  // long (it still runs when the other finds nothing): no two runs a frame at a band's edge.
  double retry_after_failure_s = 0.3;
};

struct MarkerSpec {
  std::unique_ptr<PoseEstimator> estimator;
  Pose target_from_marker;         // identity for the outer marker; a rotation about z_T
  std::vector<Vec3> key_points_T;  // where its features are, in T (handover)
  bool half_turn_symmetric = false;
  // Reset before every run: the marker is read from each frame alone (the inner markers by
  // default: the moiré cell's lights predict every wrap at its altitudes while a history
  // carried a wrong fine wrap from frame to frame where its coarse windows leave the view —
  // issue 18 —, and the small H is read better afresh than tracked; docs/close-range.md).
  bool stateless = false;
};

struct NestedStats {
  std::uint64_t frames = 0, outer = 0, inner = 0, lost = 0;
  std::uint64_t second_runs = 0;  // frames that ran both estimators
  std::uint64_t switches = 0;     // changes of the marker used between consecutive fixes
  std::uint64_t resets = 0;       // stale histories dropped before a run
  std::uint64_t half_turns = 0;   // twins chosen by the heading of the last output
  std::uint64_t held_off = 0;     // preferred markers not tried after a recent failure
};

class NestedEstimator final : public PoseEstimator {
 public:
  NestedEstimator(const CameraModel& camera, const CameraMount& mount, MarkerSpec outer,
                  MarkerSpec inner, const NestedSettings& settings);

  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override;
  void reset() override;
  std::span<const std::string_view> extra_column_names() const override;
  std::span<const std::string_view> stage_names() const override;
  std::string_view name() const override { return name_; }
  void set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) override;
  bool wants_attitude_hint() const override;

  // Extra column indices of the nested columns (after the family's).
  std::size_t marker_column() const noexcept { return family_columns_; }
  const NestedStats& stats() const noexcept { return stats_; }
  const Handover& handover() const noexcept { return handover_; }
  PoseEstimator& estimator(Source s) noexcept { return *marker(s).spec.estimator; }
  // Visibility of the last measured pose (or the prediction when nothing was measured).
  const Visibility& last_visibility() const noexcept { return last_visibility_; }

 private:
  struct Marker {
    MarkerSpec spec;
    bool has_run = false;
    std::int64_t last_run_ns = 0;
    bool has_failed = false;  // found nothing where it was preferred, at failed_ns
    std::int64_t failed_ns = 0;
  };
  Marker& marker(Source s) noexcept { return s == Source::kOuter ? outer_ : inner_; }
  // Runs one marker's estimator and maps its pose to T (kOk) or leaves it lost. `ref` (may be
  // null) is the heading a half-turn-symmetric marker's twin is chosen by, and `ref_anchored`
  // whether that heading is anchored (IMU).
  VisionMeasurement run(Source s, const ImageView& image, std::uint64_t frame, std::int64_t t_ns,
                        const VisionMeasurement* ref);
  bool recent(std::int64_t t_ns, double max_age_s) const noexcept;
  bool avoided(Source s, std::int64_t t_ns) const noexcept;
  void failed(Source s, std::int64_t t_ns) noexcept;

  Marker outer_, inner_;
  Handover handover_;
  NestedSettings settings_;
  std::string name_;
  std::vector<std::string_view> columns_;
  std::size_t family_columns_ = 0;
  // The last output (the prediction) and the marker it came from.
  bool have_last_ = false;
  Pose last_pose_;
  std::int64_t last_t_ns_ = 0;
  bool last_yaw_anchored_ = false;
  Source current_ = Source::kOuter;
  Visibility last_visibility_;
  NestedStats stats_;
};

}  // namespace deckhand::nested
