#pragma once
// Per-frame diagnostics of a SITL flight (`deckhand sitl --diag-out`): what the vision path
// measured next to what the simulator's truth gives at the same capture time, and when, so a
// bias can be traced to its term (the vision, the timing against the autopilot's fixed
// PLND_LAG, the autopilot's attitude at that lag). Three logs, each written by one thread into
// storage reserved at construction (no allocation after start), read after the threads joined:
//   FrameTruthLog  dh-capture (TruthFrameSource): the truth each frame was rendered from;
//   PoseLog        dh-vision (RecordingTap): each pose and when it was ready;
//   TruthTrack     the main thread: every SIM_STATE it saw, with its arrival time.
// format_sighting_csv() joins them; summarize_sightings() gives the per-axis figures printed.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "companion/geodetic.h"
#include "pipeline/pipeline.h"

namespace deckhand::companion {

struct FrameTruthRecord {
  std::uint64_t sequence = 0;
  std::int64_t t_capture_ns = 0;  // the frame's stamp (CLOCK_MONOTONIC)
  Vec3 t_B = Vec3::Zero();        // the target's centre in the body frame, truth
  Vec3 p_N = Vec3::Zero();
  EulerZyx attitude;
  bool covered = false;
};

struct PoseRecord {
  std::uint64_t frame = 0;
  std::int64_t t_capture_ns = 0;
  std::int64_t t_pose_ns = 0;   // when dh-vision handed it on
  Vec3 t_B = Vec3::Zero();      // measured
  Vec3 sigma_p = Vec3::Zero();  // the estimator's 1σ of the body position in T [m]
  std::uint32_t flags = 0;
};

struct TruthTrackRecord {
  std::int64_t t_rx_ns = 0;
  Vec3 p_N = Vec3::Zero();
  EulerZyx attitude;
};

// A bounded log: append() drops (and counts) past the capacity reserved up front.
template <class T>
class BoundedLog {
 public:
  explicit BoundedLog(std::size_t capacity) { items_.reserve(capacity); }
  void append(const T& v) noexcept {
    if (items_.size() < items_.capacity()) {
      items_.push_back(v);
    } else {
      ++dropped_;
    }
  }
  const std::vector<T>& items() const noexcept { return items_; }
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  std::vector<T> items_;
  std::uint64_t dropped_ = 0;
};

using FrameTruthLog = BoundedLog<FrameTruthRecord>;
using PoseLog = BoundedLog<PoseRecord>;
using TruthTrack = BoundedLog<TruthTrackRecord>;

// A PoseTap that records each pose, then hands it on to `next` (may be null).
class RecordingTap final : public pipeline::PoseTap {
 public:
  RecordingTap(PoseLog& log, pipeline::PoseTap* next) : log_(log), next_(next) {}
  void on_pose(const VisionMeasurement& m) noexcept override;

 private:
  PoseLog& log_;
  pipeline::PoseTap* next_;
};

// LANDING_TARGET's angles as ArduPilot reads them (telemetry/landing_target.h).
struct LosAngles {
  double angle_x = 0.0;
  double angle_y = 0.0;
};
LosAngles los_angles(const Vec3& t_B) noexcept;

// Per-axis statistics of the measured against the truth at the same capture time, and of the
// target position the autopilot infers: its position and attitude `lag_s` before the pose was
// handed on (ArduPilot's PLND_LAG), plus the measured vector, minus the target's true position.
struct SightingSummary {
  std::size_t poses = 0;
  double mean_dax_mrad = 0.0, sd_dax_mrad = 0.0;  // angle_x measured − truth
  double mean_day_mrad = 0.0, sd_day_mrad = 0.0;  // angle_y
  Vec3 mean_dB_m = Vec3::Zero();                  // t_B measured − truth (body FRD)
  Vec3 sd_dB_m = Vec3::Zero();
  double mean_latency_s = 0.0;  // capture → pose handed on
  double p50_latency_s = 0.0;
  std::size_t implied = 0;               // poses with a truth track around t_pose − lag
  Vec3 mean_implied_N_m = Vec3::Zero();  // inferred target − true target (NED)
  Vec3 sd_implied_N_m = Vec3::Zero();
  Vec3 mean_implied_zero_lag_N_m = Vec3::Zero();  // the same with the true capture time
};

SightingSummary summarize_sightings(const FrameTruthLog& frames, const PoseLog& poses,
                                    const TruthTrack& track, const Vec3& target_N, double lag_s,
                                    double below_height_m);

// One CSV row per pose: frame, times, measured and true t_B and angles, the inferred target
// error (the caller writes the text: cli's atomic file).
std::string format_sighting_csv(const FrameTruthLog& frames, const PoseLog& poses,
                                const TruthTrack& track, const Vec3& target_N, double lag_s);

}  // namespace deckhand::companion
