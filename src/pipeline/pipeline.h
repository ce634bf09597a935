#pragma once
// The daemon core: the stage threads of `deckhand run`, connected by the foundation's lock-free
// queues (docs/daemon.md has the picture).
//
//   dh-capture   FrameSource → FrameHandoff (the newest frame wins)
//   dh-vision    PoseEstimator → SpscRing<PoseMessage,8>
//   dh-imu       ImuSource → SpscRing<ImuSample,64>; the unit's own attitudes of the last
//                80 ms → Mailbox<ImuAttitudes> → dh-vision (the estimator's attitude hint)
//   dh-depth     (optional, set_depth) depth FrameSource → DeckTracker (region from the newest
//                marker pose, Mailbox<MarkerFix> from dh-vision) → SpscRing<DeckPlaneSample,8>
//   dh-can       (optional, set_range) RangeSource → SpscRing<RangeSample,16>; the daemon's
//                health back through Mailbox<LinkHealth> from dh-estimator
//   dh-pilot     (optional, set_pilot) PilotSource → Mailbox<PilotFrame> → dh-estimator, where
//                PilotInterpreter turns it into the flight modes' arm/engage/land/override
//   dh-estimator PeriodicLoop at ekf.imu_rate_hz: the rings → FlightCore (StateEstimator with
//                vision fused at its capture time, flight modes, LandingController)
//                → Mailbox<TimedCommand>
//   dh-ppm       PeriodicLoop at the sink's frame period: Mailbox<TimedCommand> → CommandSink
//   dh-log       LogDrain, periodic latency lines, Mailbox<TelemetrySnapshot> → TelemetrySink
//
// Every thread beats its HeartbeatBoard slot each cycle; the caller's supervisor reads
// heartbeats(). After each RT thread's first cycle (start-up) an AllocationScope counts its heap
// allocations until it stops; report() has the figures (the integration test asserts zeros).
//
// Thread model: construct, start(), request_failsafe(), stop() and report() from one control
// thread (main). The stage threads own everything else.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "config/daemon_config.h"
#include "core/frame_handoff.h"
#include "core/latency_histogram.h"
#include "core/log.h"
#include "core/mailbox.h"
#include "core/periodic_loop.h"
#include "core/rt_thread.h"
#include "core/spsc_ring.h"
#include "pipeline/flight_core.h"
#include "pipeline/heartbeat.h"
#include "pipeline/stages.h"
#include "vision/integrity_counts.h"
#include "vision/tof/deck_tracker.h"

namespace deckhand::pipeline {

// What the telemetry sink gets (latest value wins).
struct TelemetrySnapshot {
  est::NavState nav;
  flight::FlightMode mode = flight::FlightMode::kDisarmed;
  std::uint64_t sequence = 0;
};

// The telemetry/log thread's optional MAVLink sender. Thread-bound to dh-log; it may allocate
// (that thread is not real-time).
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void send(const TelemetrySnapshot& snapshot, std::int64_t now_ns) = 0;
};

// Companion mode (docs/autopilot.md): each frame's measurement handed on from dh-vision as soon
// as it is ready, before the estimator sees it (the autopilot fuses it with its own IMU).
// Called on dh-vision for every pose that is ok(); must not allocate, lock or block.
class PoseTap {
 public:
  virtual ~PoseTap() = default;
  virtual void on_pose(const VisionMeasurement& m) noexcept = 0;
};

struct PipelineOptions {
  // Without a pilot source (set_pilot): arm and engage at start (bench / dry run only;
  // the flight machine still refuses to arm without real-time scheduling unless bench_mode).
  bool auto_engage = false;
  bool auto_land = false;                               // also request the landing once hovering
  std::int64_t report_period_ns = 5 * 1'000'000'000LL;  // periodic latency lines in the log
};

// Per RT thread: heap allocations after its first cycle (must be 0), and cycles run.
struct ThreadFigures {
  std::uint64_t cycles = 0;
  std::uint64_t allocations = 0;
  bool got_realtime = false;
};

struct PipelineReport {
  std::uint64_t frames_captured = 0;
  std::uint64_t frames_dropped = 0;  // replaced by a newer one before vision took them
  std::uint64_t frames_processed = 0;
  std::uint64_t poses_ok = 0;
  std::uint64_t poses_dropped = 0;   // vision ring full
  std::uint64_t attitude_hints = 0;  // frames handed the IMU's attitude at their capture
  IntegrityCounts integrity;         // the estimator's cross-check and history flags
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_dropped = 0;       // IMU ring full
  std::uint64_t depth_frames = 0;      // range-camera frames captured (set_depth)
  std::uint64_t deck_planes = 0;       // ... with a plane fitted
  std::uint64_t deck_from_marker = 0;  // ... whose region came from a fresh marker pose
  std::uint64_t deck_dropped = 0;      // deck ring full
  std::uint64_t range_samples = 0;     // range readings received (set_range)
  std::uint64_t range_dropped = 0;     // range ring full
  std::uint64_t pilot_frames = 0;      // receiver frames (set_pilot)
  flight::PilotStats pilot;            // as the estimator saw them
  est::InputCounters inputs;
  est::FusionCounters fusion;
  std::uint64_t control_steps = 0;
  std::uint64_t commands_valid = 0;  // steps on which deckhand flew
  flight::FlightMode final_mode = flight::FlightMode::kDisarmed;
  std::uint64_t transitions = 0;
  std::uint64_t ppm_frames = 0;
  std::uint64_t ppm_command_frames = 0;   // frames carrying a valid, fresh command
  std::uint64_t ppm_failsafe_frames = 0;  // frames sent after request_failsafe()
  LatencyHistogram capture_to_pose;       // vision done − capture
  LatencyHistogram pose_to_control;       // command published − pose available (after vision)
  LatencyHistogram capture_to_control;    // command published − capture
  LatencyHistogram control_to_ppm;        // PPM frame handed to the sink − command published
  LatencyHistogram capture_to_ppm;        // PPM frame − capture
  LoopStats estimator_loop;
  LoopStats ppm_loop;
  ThreadFigures capture, vision, imu, estimator, ppm, depth, can, pilot_thread;
  std::uint64_t log_written = 0;
  std::uint64_t log_dropped = 0;
  // After stop(): camera (and range-camera) buffers some FrameRef still held, i.e. leaked.
  std::size_t frames_held_at_exit = 0;
  std::size_t depth_frames_held_at_exit = 0;
};

// Text lines for the shutdown report (and the tests' failure messages).
std::string format_report(const PipelineReport& r);

class Pipeline {
 public:
  // `drain` must outlive the pipeline; `telemetry` may be null (disabled).
  Pipeline(const DaemonConfig& config, const PipelineOptions& options,
           std::unique_ptr<PoseEstimator> estimator, std::unique_ptr<FrameSource> frames,
           std::unique_ptr<ImuSource> imu, std::unique_ptr<CommandSink> ppm, LogDrain& drain,
           std::unique_ptr<TelemetrySink> telemetry = nullptr);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // The range camera (docs/tof.md): its frames and the tracker that fits the deck plane in them,
  // run by dh-depth. Call before start(); without it there is no dh-depth.
  void set_depth(std::unique_ptr<FrameSource> frames, std::unique_ptr<tof::DeckTracker> tracker);

  // A range sensor (DroneCAN rangefinder), run by dh-can; its readings go to the EKF's range
  // update. Call before start().
  void set_range(std::unique_ptr<RangeSource> range);
  // The pilot's receiver, run by dh-pilot: from then on the flight modes take arm, engage, land
  // and override from it ([pilot]), not from PipelineOptions. Call before start().
  void set_pilot(std::unique_ptr<PilotSource> pilot);
  // Companion mode: every ok() pose also goes to `tap` (lent; must outlive the pipeline). Call
  // before start().
  void set_pose_tap(PoseTap* tap) noexcept {
    if (!started_) {
      pose_tap_ = tap;
    }
  }

  void start();
  // PPM to failsafe first: from the next PPM frame on, commands are ignored and the sink sends
  // its failsafe. Returns once at least one failsafe frame went out (or after `timeout_ns`).
  bool request_failsafe(std::int64_t timeout_ns = 500 * 1'000'000LL);
  // Stops and joins every thread (capture and vision first, PPM last). Idempotent.
  void stop();
  bool running() const noexcept { return started_ && !stopped_; }
  // The frame source reported its end (dry run finished).
  bool source_finished() const noexcept { return frames_ended_.load(std::memory_order_acquire); }
  HeartbeatBoard& heartbeats() noexcept { return heartbeats_; }
  // Valid after stop().
  const PipelineReport& report() const noexcept { return report_; }

 private:
  void capture_main() noexcept;
  void vision_main() noexcept;
  void imu_main() noexcept;
  // Where a batch-polling front end (IMU, CAN range) counts what it received and what a full
  // ring turned away.
  struct BatchCounters {
    ThreadFigures& fig;
    std::uint64_t& received;
    std::uint64_t& dropped;
  };
  template <typename Sample, std::size_t N, typename Poll, typename Ring>
  void forward_batches(Poll&& poll, Ring& ring, BatchCounters counters,
                       HeartbeatBoard::Slot slot) noexcept;
  void depth_main() noexcept;
  void can_main() noexcept;
  void pilot_main() noexcept;
  void estimator_main() noexcept;
  void ppm_main() noexcept;
  void log_main();
  void estimator_cycle(std::int64_t now_ns) noexcept;
  PoseMessage& vision_scratch() noexcept;

  DaemonConfig config_;
  PipelineOptions options_;
  std::unique_ptr<PoseEstimator> pose_estimator_;
  std::unique_ptr<FrameSource> frames_;
  std::unique_ptr<ImuSource> imu_;
  std::unique_ptr<CommandSink> ppm_;
  LogDrain& drain_;
  std::unique_ptr<TelemetrySink> telemetry_;
  std::unique_ptr<FrameSource> depth_frames_;
  std::unique_ptr<tof::DeckTracker> deck_tracker_;
  std::unique_ptr<RangeSource> range_;
  std::unique_ptr<PilotSource> pilot_source_;
  PoseTap* pose_tap_ = nullptr;

  // Queues (inside this heap object: constructed at start-up).
  FrameHandoff frame_handoff_;
  SpscRing<PoseMessage, 8> pose_ring_;
  SpscRing<est::ImuSample, 64> imu_ring_;
  Mailbox<TimedCommand> commands_;
  // dh-vision → dh-depth: the newest marker pose, for the depth frame's region.
  struct MarkerFix {
    Pose target_from_body;
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
    std::int64_t t_capture_ns = -1;  // -1: none yet
  };
  Mailbox<MarkerFix> marker_box_;
  // dh-imu → dh-vision: the IMU unit's own attitudes (GX1 0x31, MIP Euler) of the last 80 ms at
  // 200 Hz, for the attitude hint at a frame's capture time (PoseEstimator::set_attitude_hint).
  struct ImuAttitudes {
    static constexpr int kCount = 16;
    std::array<std::int64_t, kCount> t_ns{};
    std::array<EulerZyx, kCount> attitude{};
    int count = 0;  // valid entries
    int next = 0;   // where the next sample goes
  };
  Mailbox<ImuAttitudes> attitude_box_;
  SpscRing<est::DeckPlaneSample, 8> deck_ring_;
  SpscRing<est::RangeSample, 16> range_ring_;
  Mailbox<LinkHealth> health_box_;         // dh-estimator → dh-can
  Mailbox<flight::PilotFrame> pilot_box_;  // dh-pilot → dh-estimator
  Mailbox<TelemetrySnapshot> telemetry_box_;

  LogChannel* log_capture_;
  LogChannel* log_vision_;
  LogChannel* log_estimator_;
  LogChannel* log_ppm_;
  LogChannel* log_depth_;
  LogChannel* log_can_;

  // Estimator-thread state.
  FlightCore core_;
  std::int64_t newest_pose_ns_ = 0;
  bool new_pose_ = false;
  std::uint64_t telemetry_seq_ = 0;
  std::int64_t last_report_ns_ = 0;
  bool realtime_ok_ = false;
  PoseMessage vision_scratch_;  // vision-thread scratch: the measurement is too big to copy twice

  HeartbeatBoard heartbeats_;
  HeartbeatBoard::Slot hb_capture_ = 0, hb_vision_ = 0, hb_imu_ = 0, hb_estimator_ = 0, hb_ppm_ = 0,
                       hb_log_ = 0, hb_depth_ = 0, hb_can_ = 0, hb_pilot_ = 0;

  std::atomic<bool> stop_frontend_{false};  // capture, vision, imu
  std::atomic<bool> stop_estimator_{false};
  std::atomic<bool> stop_ppm_{false};
  std::atomic<bool> stop_log_{false};
  std::atomic<bool> failsafe_{false};
  std::atomic<std::uint64_t> failsafe_frames_{0};
  std::atomic<bool> frames_ended_{false};

  PipelineReport report_;  // each field written by its one thread; read after join
  RtThread capture_thread_, vision_thread_, imu_thread_, estimator_thread_, ppm_thread_,
      log_thread_, depth_thread_, can_thread_, pilot_thread_;
  bool started_ = false;
  bool stopped_ = false;
};

}  // namespace deckhand::pipeline
