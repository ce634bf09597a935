#include "pipeline/pipeline.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <span>

#include "core/alloc_counter.h"
#include "core/clock.h"
#include "core/periodic_loop.h"

namespace deckhand::pipeline {
namespace {

using flight::FlightMode;

// Generous allowances: the supervisor must catch a hung thread, not a slow frame under a
// sanitizer or qemu (vision is the heaviest stage).
constexpr std::int64_t kAllowanceNs = 1'000 * kNsPerMs;
constexpr std::int64_t kVisionAllowanceNs = 3'000 * kNsPerMs;
constexpr int kPollTimeoutMs = 50;

void sleep_for_ns(std::int64_t ns) noexcept {
  timespec ts{static_cast<time_t>(ns / kNsPerS), static_cast<long>(ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
  }
}

double us(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-3;
}

void hist_line(std::string& out, const char* name, const LatencyHistogram& h) {
  char line[200];
  std::snprintf(line, sizeof line, "  %-20s n=%-7llu p50=%9.1f us p99=%9.1f us max=%9.1f us\n",
                name, static_cast<unsigned long long>(h.count()), us(h.quantile_ns(0.5)),
                us(h.quantile_ns(0.99)), us(h.max_ns()));
  out += line;
}

void thread_line(std::string& out, const char* name, const ThreadFigures& f) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-12s cycles=%-8llu rt_allocations=%llu realtime=%s\n", name,
                static_cast<unsigned long long>(f.cycles),
                static_cast<unsigned long long>(f.allocations), f.got_realtime ? "yes" : "no");
  out += line;
}

}  // namespace

std::string format_report(const PipelineReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "frames: captured=%llu dropped=%llu processed=%llu poses_ok=%llu "
                "poses_dropped=%llu\n",
                static_cast<unsigned long long>(r.frames_captured),
                static_cast<unsigned long long>(r.frames_dropped),
                static_cast<unsigned long long>(r.frames_processed),
                static_cast<unsigned long long>(r.poses_ok),
                static_cast<unsigned long long>(r.poses_dropped));
  out += line;
  std::snprintf(line, sizeof line,
                "vision: cross_check_resolved=%llu cross_check_failed=%llu history_dropped=%llu "
                "attitude_hints=%llu\n",
                static_cast<unsigned long long>(r.integrity.cross_check_resolved),
                static_cast<unsigned long long>(r.integrity.cross_check_failed),
                static_cast<unsigned long long>(r.integrity.history_dropped),
                static_cast<unsigned long long>(r.attitude_hints));
  out += line;
  std::snprintf(line, sizeof line,
                "imu: samples=%llu dropped=%llu accepted=%llu rejected=%llu gaps=%llu\n",
                static_cast<unsigned long long>(r.imu_samples),
                static_cast<unsigned long long>(r.imu_dropped),
                static_cast<unsigned long long>(r.inputs.imu_accepted),
                static_cast<unsigned long long>(r.inputs.imu_rejected),
                static_cast<unsigned long long>(r.inputs.imu_gaps));
  out += line;
  if (r.depth_frames > 0 || r.depth.cycles > 0) {
    std::snprintf(line, sizeof line,
                  "depth: frames=%llu planes=%llu from_marker=%llu dropped=%llu deck_accepted=%u "
                  "deck_rejected=%u deck_invalid=%u\n",
                  static_cast<unsigned long long>(r.depth_frames),
                  static_cast<unsigned long long>(r.deck_planes),
                  static_cast<unsigned long long>(r.deck_from_marker),
                  static_cast<unsigned long long>(r.deck_dropped), r.fusion.deck_accepted,
                  r.fusion.deck_rejected, r.fusion.deck_invalid);
    out += line;
  }
  if (r.pilot_thread.cycles > 0) {
    std::snprintf(line, sizeof line, "pilot: frames=%llu link_losses=%llu overrides=%llu\n",
                  static_cast<unsigned long long>(r.pilot_frames),
                  static_cast<unsigned long long>(r.pilot.link_losses),
                  static_cast<unsigned long long>(r.pilot.overrides));
    out += line;
  }
  if (r.can.cycles > 0) {
    std::snprintf(line, sizeof line,
                  "range: samples=%llu dropped=%llu range_accepted=%u range_rejected=%u "
                  "range_invalid=%u\n",
                  static_cast<unsigned long long>(r.range_samples),
                  static_cast<unsigned long long>(r.range_dropped), r.fusion.range_accepted,
                  r.fusion.range_rejected, r.fusion.range_invalid);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "ekf: vision_accepted=%u vision_rejected=%u vision_lost=%llu vision_invalid=%llu "
                "initialisations=%u\n",
                r.fusion.vision_accepted, r.fusion.vision_rejected,
                static_cast<unsigned long long>(r.inputs.vision_lost),
                static_cast<unsigned long long>(r.inputs.vision_invalid), r.fusion.initialisations);
  out += line;
  // NIS (issue 18): per kind of update, the mean over the accepted ones and the 95 % band of a
  // mean of that many χ²(dof) values (estimation/nis.h).
  {
    const est::NisCounters& n = r.fusion.nis;
    const std::pair<const char*, const est::NisChannel*> channels[] = {
        {"vision_position", &n.vision_position},
        {"vision_yaw", &n.vision_yaw},
        {"vision_tilt", &n.vision_tilt},
        {"deck", &n.deck},
        {"range", &n.range}};
    std::string nis = "nis:";
    for (const auto& [name, c] : channels) {
      if (c->count + c->gated == 0) {
        continue;
      }
      const est::NisBand band = est::nis_band(*c);
      std::snprintf(line, sizeof line, " %s=%.4g/%u (n=%u gated=%u band %.4g..%.4g)", name,
                    c->mean(), c->dof, c->count, c->gated, band.lo, band.hi);
      nis += line;
    }
    if (nis.size() > 4) {
      out += nis + "\n";
    }
  }
  std::snprintf(
      line, sizeof line, "delay: too_late=%llu dropped=%llu replays=%llu max_replay_steps=%u\n",
      static_cast<unsigned long long>(r.inputs.delay.measurements_too_late),
      static_cast<unsigned long long>(r.inputs.delay.measurements_dropped),
      static_cast<unsigned long long>(r.inputs.delay.replays), r.inputs.delay.max_replay_steps);
  out += line;
  std::snprintf(line, sizeof line, "control: steps=%llu flying=%llu mode=%s transitions=%llu\n",
                static_cast<unsigned long long>(r.control_steps),
                static_cast<unsigned long long>(r.commands_valid), flight::to_string(r.final_mode),
                static_cast<unsigned long long>(r.transitions));
  out += line;
  std::snprintf(line, sizeof line, "ppm: frames=%llu with_command=%llu failsafe=%llu\n",
                static_cast<unsigned long long>(r.ppm_frames),
                static_cast<unsigned long long>(r.ppm_command_frames),
                static_cast<unsigned long long>(r.ppm_failsafe_frames));
  out += line;
  out += "latency:\n";
  hist_line(out, "capture->pose", r.capture_to_pose);
  hist_line(out, "pose->control", r.pose_to_control);
  hist_line(out, "capture->control", r.capture_to_control);
  hist_line(out, "control->ppm", r.control_to_ppm);
  hist_line(out, "capture->ppm", r.capture_to_ppm);
  std::snprintf(line, sizeof line,
                "loops: estimator cycles=%llu overruns=%llu; ppm cycles=%llu overruns=%llu\n",
                static_cast<unsigned long long>(r.estimator_loop.cycles),
                static_cast<unsigned long long>(r.estimator_loop.overruns),
                static_cast<unsigned long long>(r.ppm_loop.cycles),
                static_cast<unsigned long long>(r.ppm_loop.overruns));
  out += line;
  std::snprintf(line, sizeof line, "buffers: held_at_exit=%zu depth_held_at_exit=%zu\n",
                r.frames_held_at_exit, r.depth_frames_held_at_exit);
  out += line;
  out += "threads:\n";
  thread_line(out, "dh-capture", r.capture);
  thread_line(out, "dh-vision", r.vision);
  thread_line(out, "dh-imu", r.imu);
  thread_line(out, "dh-estimator", r.estimator);
  thread_line(out, "dh-ppm", r.ppm);
  if (r.depth_frames > 0 || r.depth.cycles > 0) {
    thread_line(out, "dh-depth", r.depth);
  }
  if (r.can.cycles > 0) {
    thread_line(out, "dh-can", r.can);
  }
  if (r.pilot_thread.cycles > 0) {
    thread_line(out, "dh-pilot", r.pilot_thread);
  }
  std::snprintf(line, sizeof line, "log: written=%llu dropped=%llu\n",
                static_cast<unsigned long long>(r.log_written),
                static_cast<unsigned long long>(r.log_dropped));
  out += line;
  return out;
}

Pipeline::Pipeline(const DaemonConfig& config, const PipelineOptions& options,
                   std::unique_ptr<PoseEstimator> estimator, std::unique_ptr<FrameSource> frames,
                   std::unique_ptr<ImuSource> imu, std::unique_ptr<CommandSink> ppm,
                   LogDrain& drain, std::unique_ptr<TelemetrySink> telemetry)
    : config_(config),
      options_(options),
      pose_estimator_(std::move(estimator)),
      frames_(std::move(frames)),
      imu_(std::move(imu)),
      ppm_(std::move(ppm)),
      drain_(drain),
      telemetry_(std::move(telemetry)),
      log_capture_(&drain.make_channel("dh-capture")),
      log_vision_(&drain.make_channel("dh-vision")),
      log_estimator_(&drain.make_channel("dh-estimator")),
      log_ppm_(&drain.make_channel("dh-ppm")),
      log_depth_(&drain.make_channel("dh-depth")),
      log_can_(&drain.make_channel("dh-can")),
      core_(config, log_estimator_) {
  hb_capture_ = heartbeats_.add("dh-capture", kAllowanceNs);
  hb_vision_ = heartbeats_.add("dh-vision", kVisionAllowanceNs);
  hb_imu_ = heartbeats_.add("dh-imu", kAllowanceNs);
  hb_estimator_ = heartbeats_.add("dh-estimator", kAllowanceNs);
  hb_ppm_ = heartbeats_.add("dh-ppm", kAllowanceNs);
  hb_log_ = heartbeats_.add("dh-log", kAllowanceNs);
}

Pipeline::~Pipeline() {
  stop();
}

void Pipeline::set_depth(std::unique_ptr<FrameSource> frames,
                         std::unique_ptr<tof::DeckTracker> tracker) {
  if (started_ || !frames || !tracker) {
    return;
  }
  depth_frames_ = std::move(frames);
  deck_tracker_ = std::move(tracker);
  hb_depth_ = heartbeats_.add("dh-depth", kAllowanceNs);
}

void Pipeline::set_range(std::unique_ptr<RangeSource> range) {
  if (started_ || !range) {
    return;
  }
  range_ = std::move(range);
  hb_can_ = heartbeats_.add("dh-can", kAllowanceNs);
}

void Pipeline::set_pilot(std::unique_ptr<PilotSource> pilot) {
  if (started_ || !pilot) {
    return;
  }
  pilot_source_ = std::move(pilot);
  hb_pilot_ = heartbeats_.add("dh-pilot", kAllowanceNs);
}

void Pipeline::start() {
  if (started_) {
    return;
  }
  started_ = true;
  core_.start(monotonic_ns());
  // Consumers before producers, so nothing queues up before its reader runs.
  log_thread_ = RtThread(config_.thread(ThreadRole::kLog), [this] { log_main(); });
  ppm_thread_ = RtThread(config_.thread(ThreadRole::kPpm), [this] { ppm_main(); });
  estimator_thread_ =
      RtThread(config_.thread(ThreadRole::kEstimator), [this] { estimator_main(); });
  imu_thread_ = RtThread(config_.thread(ThreadRole::kImu), [this] { imu_main(); });
  vision_thread_ = RtThread(config_.thread(ThreadRole::kVision), [this] { vision_main(); });
  capture_thread_ = RtThread(config_.thread(ThreadRole::kCapture), [this] { capture_main(); });
  if (depth_frames_) {
    depth_thread_ = RtThread(config_.thread(ThreadRole::kDepth), [this] { depth_main(); });
  }
  if (range_) {
    can_thread_ = RtThread(config_.thread(ThreadRole::kCan), [this] { can_main(); });
  }
  if (pilot_source_) {
    pilot_thread_ = RtThread(config_.thread(ThreadRole::kPilot), [this] { pilot_main(); });
  }
  for (RtThread* t : {&log_thread_, &ppm_thread_, &estimator_thread_, &imu_thread_, &vision_thread_,
                      &capture_thread_}) {
    t->wait_started();
  }
  if (depth_frames_) {
    depth_thread_.wait_started();
    report_.depth.got_realtime = depth_thread_.got_realtime();
  }
  if (range_) {
    can_thread_.wait_started();
    report_.can.got_realtime = can_thread_.got_realtime();
  }
  if (pilot_source_) {
    pilot_thread_.wait_started();
    report_.pilot_thread.got_realtime = pilot_thread_.got_realtime();
  }
  report_.capture.got_realtime = capture_thread_.got_realtime();
  report_.vision.got_realtime = vision_thread_.got_realtime();
  report_.imu.got_realtime = imu_thread_.got_realtime();
  report_.estimator.got_realtime = estimator_thread_.got_realtime();
  report_.ppm.got_realtime = ppm_thread_.got_realtime();
}

bool Pipeline::request_failsafe(std::int64_t timeout_ns) {
  const std::uint64_t before = failsafe_frames_.load(std::memory_order_acquire);
  failsafe_.store(true, std::memory_order_release);
  if (!started_ || stopped_) {
    return false;
  }
  const std::int64_t deadline = monotonic_ns() + timeout_ns;
  while (failsafe_frames_.load(std::memory_order_acquire) == before) {
    if (monotonic_ns() > deadline) {
      return false;
    }
    sleep_for_ns(kNsPerMs);
  }
  return true;
}

void Pipeline::stop() {
  if (!started_ || stopped_) {
    return;
  }
  if (!failsafe_.load(std::memory_order_acquire)) {
    request_failsafe();
  }
  stop_frontend_.store(true, std::memory_order_release);
  capture_thread_.join();
  vision_thread_.join();
  imu_thread_.join();
  if (depth_frames_) {
    depth_thread_.join();
  }
  if (range_) {
    can_thread_.join();
  }
  if (pilot_source_) {
    pilot_thread_.join();
  }
  stop_estimator_.store(true, std::memory_order_release);
  estimator_thread_.join();
  stop_ppm_.store(true, std::memory_order_release);
  ppm_thread_.join();
  stop_log_.store(true, std::memory_order_release);
  log_thread_.join();
  // A frame vision never took is let go here; after that every buffer must be back.
  frame_handoff_.release_all();
  report_.frames_held_at_exit = frames_->frames_held();
  report_.depth_frames_held_at_exit = depth_frames_ ? depth_frames_->frames_held() : 0;
  stopped_ = true;
}

void Pipeline::capture_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.capture;
  bool ended = false;
  while (!stop_frontend_.load(std::memory_order_acquire)) {
    if (ended) {
      sleep_for_ns(20 * kNsPerMs);
    } else {
      FrameRef frame;
      const SourcePoll r = frames_->next(frame, kPollTimeoutMs);
      if (r == SourcePoll::kEnd) {
        ended = true;
        log_capture_->log(LogLevel::kNotice, "frame source {} finished after {} frames",
                          frames_->name(), report_.frames_captured);
        frames_ended_.store(true, std::memory_order_release);
      } else if (r == SourcePoll::kFrame) {
        ++report_.frames_captured;
        if (frame_handoff_.offer(std::move(frame))) {
          ++report_.frames_dropped;  // vision is behind: the older frame went back
        }
      }
    }
    heartbeats_.beat(hb_capture_, monotonic_ns());
    ++fig.cycles;
    if (!scope) {
      scope.emplace();  // the first cycle is start-up (first buffers, first log record)
    }
  }
  fig.allocations = scope ? scope->allocations() : 0;
}

void Pipeline::vision_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.vision;
  const bool wants_hint = pose_estimator_->wants_attitude_hint();
  while (!stop_frontend_.load(std::memory_order_acquire)) {
    FrameRef frame;
    if (!frame_handoff_.take(frame)) {
      sleep_for_ns(kNsPerMs);  // the vision thread's wait point
    } else {
      const FrameInfo& info = frame.info();
      const std::int64_t t_capture = info.t_capture_ns;
      PoseMessage& msg = vision_scratch();
      if (wants_hint) {
        (void)attitude_box_.refresh();
        const ImuAttitudes& a = attitude_box_.latest();
        int best = -1;
        std::int64_t best_dt = 0;
        for (int i = 0; i < a.count; ++i) {
          const std::int64_t dt = std::abs(a.t_ns[static_cast<std::size_t>(i)] - t_capture);
          if (best < 0 || dt < best_dt) {
            best = i;
            best_dt = dt;
          }
        }
        if (best >= 0) {  // the estimator judges the sample's age against its own bound
          pose_estimator_->set_attitude_hint(a.attitude[static_cast<std::size_t>(best)],
                                             a.t_ns[static_cast<std::size_t>(best)]);
          ++report_.attitude_hints;
        }
      }
      msg.measurement = pose_estimator_->process(frame.view(), info.sequence, t_capture);
      frame.reset();  // the buffer may go back to the camera now
      msg.t_pose_ns = monotonic_ns();
      report_.capture_to_pose.add(msg.t_pose_ns - t_capture);
      ++report_.frames_processed;
      report_.integrity.add(msg.measurement.flags);
      if (msg.measurement.ok()) {
        ++report_.poses_ok;
        if (pose_tap_ != nullptr) {
          pose_tap_->on_pose(msg.measurement);
        }
        if (depth_frames_) {
          MarkerFix& fix = marker_box_.writable();
          fix.target_from_body = msg.measurement.target_from_body;
          fix.covariance = msg.measurement.covariance;  // widens the paint mask
          fix.t_capture_ns = t_capture;
          marker_box_.publish_written();
        }
      }
      if (!pose_ring_.try_push(msg)) {
        ++report_.poses_dropped;
      }
      ++fig.cycles;
      if (!scope) {
        scope.emplace();  // the estimator sizes its buffers on the first frame
      }
    }
    heartbeats_.beat(hb_vision_, monotonic_ns());
  }
  fig.allocations = scope ? scope->allocations() : 0;
}

PoseMessage& Pipeline::vision_scratch() noexcept {
  return vision_scratch_;
}

template <typename Sample, std::size_t N, typename Poll, typename Ring>
void Pipeline::forward_batches(Poll&& poll, Ring& ring, BatchCounters counters,
                               HeartbeatBoard::Slot slot) noexcept {
  std::optional<AllocationScope> scope;
  std::array<Sample, N> batch{};
  while (!stop_frontend_.load(std::memory_order_acquire)) {
    const std::size_t n = poll(std::span<Sample>(batch));
    for (std::size_t i = 0; i < n; ++i) {
      ++counters.received;
      if (!ring.try_push(batch[i])) {
        ++counters.dropped;
      }
    }
    heartbeats_.beat(slot, monotonic_ns());
    ++counters.fig.cycles;
    if (!scope) {
      scope.emplace();  // the first cycle is start-up
    }
  }
  counters.fig.allocations = scope ? scope->allocations() : 0;
}

void Pipeline::imu_main() noexcept {
  ImuAttitudes history;  // this thread's copy; each batch with an attitude publishes it
  forward_batches<est::ImuSample, ImuSource::kMaxBatch>(
      [this, &history](std::span<est::ImuSample> batch) {
        const std::size_t n = imu_->poll(batch, kPollTimeoutMs);
        bool any = false;
        for (std::size_t i = 0; i < n; ++i) {
          if (batch[i].has_attitude) {
            const auto k = static_cast<std::size_t>(history.next);
            history.t_ns[k] = batch[i].t_ns;
            history.attitude[k] = batch[i].attitude;
            history.next = (history.next + 1) % ImuAttitudes::kCount;
            history.count = std::min(history.count + 1, ImuAttitudes::kCount);
            any = true;
          }
        }
        if (any) {
          attitude_box_.publish(history);
        }
        return n;
      },
      imu_ring_, {report_.imu, report_.imu_samples, report_.imu_dropped}, hb_imu_);
}

void Pipeline::depth_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.depth;
  std::int64_t marker_t = -1;
  while (!stop_frontend_.load(std::memory_order_acquire)) {
    FrameRef frame;
    const SourcePoll r = depth_frames_->next(frame, kPollTimeoutMs);
    if (r == SourcePoll::kEnd) {
      sleep_for_ns(20 * kNsPerMs);
    } else if (r == SourcePoll::kFrame) {
      ++report_.depth_frames;
      if (marker_box_.refresh() && marker_box_.latest().t_capture_ns != marker_t) {
        marker_t = marker_box_.latest().t_capture_ns;
        deck_tracker_->set_marker_pose(marker_box_.latest().target_from_body, marker_t,
                                       marker_box_.latest().covariance);
      }
      const ImageView v = frame.view();
      const std::int64_t t_capture = frame.info().t_capture_ns;
      const std::span<const std::uint8_t> bytes(
          v.data, v.stride_bytes * static_cast<std::size_t>(v.height));
      const tof::DeckMeasurement m = deck_tracker_->measure(bytes, t_capture);
      frame.reset();  // back to the camera before the ring push
      if (m.plane.ok()) {
        ++report_.deck_planes;
        report_.deck_from_marker += m.roi == tof::RoiSource::kMarker ? 1 : 0;
        est::DeckPlaneSample d;
        d.t_ns = t_capture;
        d.height_m = m.plane.height_m;
        d.roll_rad = m.plane.roll_rad;
        d.pitch_rad = m.plane.pitch_rad;
        d.sigma = m.plane.covariance.diagonal().cwiseSqrt();
        if (!deck_ring_.try_push(d)) {
          ++report_.deck_dropped;
        }
      }
      ++fig.cycles;
      if (!scope) {
        scope.emplace();  // the first frame is start-up
      }
    }
    heartbeats_.beat(hb_depth_, monotonic_ns());
  }
  fig.allocations = scope ? scope->allocations() : 0;
}

void Pipeline::can_main() noexcept {
  forward_batches<est::RangeSample, RangeSource::kMaxBatch>(
      [this](std::span<est::RangeSample> batch) {
        (void)health_box_.refresh();
        return range_->poll(batch, health_box_.latest(), kPollTimeoutMs);
      },
      range_ring_, {report_.can, report_.range_samples, report_.range_dropped}, hb_can_);
}

void Pipeline::pilot_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.pilot_thread;
  while (!stop_frontend_.load(std::memory_order_acquire)) {
    flight::PilotFrame& f = pilot_box_.writable();
    if (pilot_source_->poll(f, kPollTimeoutMs)) {
      ++report_.pilot_frames;
      pilot_box_.publish_written();
    }
    heartbeats_.beat(hb_pilot_, monotonic_ns());
    ++fig.cycles;
    if (!scope) {
      scope.emplace();
    }
  }
  fig.allocations = scope ? scope->allocations() : 0;
}

void Pipeline::estimator_cycle(std::int64_t now_ns) noexcept {
  while (const est::ImuSample* s = imu_ring_.front()) {
    core_.add_imu(*s);
    imu_ring_.pop();
  }
  while (PoseMessage* p = pose_ring_.front()) {
    if (core_.add_vision(p->measurement)) {
      newest_pose_ns_ = p->t_pose_ns;
      new_pose_ = true;
    }
    pose_ring_.pop();
  }
  while (const est::DeckPlaneSample* d = deck_ring_.front()) {
    core_.add_deck_plane(*d);
    deck_ring_.pop();
  }
  while (const est::RangeSample* r = range_ring_.front()) {
    core_.add_range(*r);
    range_ring_.pop();
  }

  const flight::PilotFrame* pilot = nullptr;
  if (pilot_source_) {
    (void)pilot_box_.refresh();
    pilot = &pilot_box_.latest();
  }
  OperatorRequests ops;
  ops.arm = options_.auto_engage;
  // Engaging acts on the switch's rising edge once armed, so it goes up one step after arming.
  ops.engage = options_.auto_engage && core_.mode() != FlightMode::kDisarmed;
  ops.land = options_.auto_land;
  const CoreCommand step = core_.step(now_ns, pilot, ops, realtime_ok_);
  const est::NavState& nav = core_.nav();
  const FlightMode mode = step.mode;
  if (range_) {
    LinkHealth& h = health_box_.writable();
    h.initialising = !nav.valid();
    h.imu_ok = nav.t_ns > 0 && now_ns - nav.t_ns < 100 * kNsPerMs;
    h.vision_ok = nav.status == est::NavStatus::kTracking;
    h.failsafe = mode == FlightMode::kFailsafe || failsafe_.load(std::memory_order_relaxed);
    health_box_.publish_written();
  }

  TimedCommand& cmd = commands_.writable();
  cmd.valid = step.valid;
  cmd.command = step.sticks;
  report_.commands_valid += step.valid ? 1 : 0;
  cmd.t_capture_ns = core_.newest_capture_ns();
  cmd.t_ns = monotonic_ns();
  const std::int64_t t_published = cmd.t_ns;
  commands_.publish_written();
  ++report_.control_steps;
  if (new_pose_) {
    report_.pose_to_control.add(t_published - newest_pose_ns_);
    report_.capture_to_control.add(t_published - core_.newest_capture_ns());
    new_pose_ = false;
  }

  TelemetrySnapshot& snap = telemetry_box_.writable();
  snap.nav = nav;
  snap.mode = mode;
  snap.sequence = ++telemetry_seq_;
  telemetry_box_.publish_written();

  if (now_ns - last_report_ns_ >= options_.report_period_ns) {
    last_report_ns_ = now_ns;
    log_estimator_->log(
        LogLevel::kInfo, "latency pose->control p99 {} us, capture->control p99 {} us (n={})",
        us(report_.pose_to_control.quantile_ns(0.99)),
        us(report_.capture_to_control.quantile_ns(0.99)), report_.capture_to_control.count());
  }
}

void Pipeline::estimator_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.estimator;
  // Start-up, before the guarded cycles: realtime_report() copies a string.
  const RealtimeReport rt = realtime_report();
  realtime_ok_ = rt.memory_locked && rt.all_threads_realtime;
  last_report_ns_ = monotonic_ns();
  const double rate = config_.ekf.imu_rate_hz > 0 ? config_.ekf.imu_rate_hz : 200.0;
  PeriodicLoop loop(static_cast<std::int64_t>(1e9 / rate));
  while (!stop_estimator_.load(std::memory_order_acquire)) {
    loop.wait();
    estimator_cycle(monotonic_ns());
    heartbeats_.beat(hb_estimator_, monotonic_ns());
    ++fig.cycles;
    if (!scope) {
      scope.emplace();
    }
  }
  fig.allocations = scope ? scope->allocations() : 0;
  report_.inputs = core_.estimator().input_counters();
  report_.fusion = core_.nav().counters;
  report_.final_mode = core_.mode();
  report_.transitions = core_.modes().transitions();
  report_.pilot = core_.pilot().stats();
  report_.estimator_loop = loop.stats();
}

void Pipeline::ppm_main() noexcept {
  std::optional<AllocationScope> scope;
  ThreadFigures& fig = report_.ppm;
  PeriodicLoop loop(ppm_->frame_period_ns());
  std::int64_t last_command_ns = 0;
  std::int64_t last_capture_ns = 0;
  std::int64_t last_report_ns = monotonic_ns();
  TimedCommand failsafe_command;  // valid = false
  while (!stop_ppm_.load(std::memory_order_acquire)) {
    const std::int64_t frame_start = loop.wait();
    const std::int64_t now = monotonic_ns();
    commands_.refresh();
    const TimedCommand& cmd = commands_.latest();
    const bool failsafe = failsafe_.load(std::memory_order_acquire);
    ppm_->emit(failsafe ? failsafe_command : cmd, frame_start, now);
    ++report_.ppm_frames;
    if (failsafe) {
      ++report_.ppm_failsafe_frames;
      failsafe_frames_.fetch_add(1, std::memory_order_acq_rel);
    } else if (cmd.valid) {
      ++report_.ppm_command_frames;
      if (cmd.t_ns != last_command_ns) {
        last_command_ns = cmd.t_ns;
        report_.control_to_ppm.add(now - cmd.t_ns);
        if (cmd.t_capture_ns > 0 && cmd.t_capture_ns != last_capture_ns) {
          last_capture_ns = cmd.t_capture_ns;
          report_.capture_to_ppm.add(now - cmd.t_capture_ns);
        }
      }
    }
    if (now - last_report_ns >= options_.report_period_ns) {
      last_report_ns = now;
      log_ppm_->log(LogLevel::kInfo, "latency control->ppm p99 {} us, capture->ppm p99 {} us",
                    us(report_.control_to_ppm.quantile_ns(0.99)),
                    us(report_.capture_to_ppm.quantile_ns(0.99)));
    }
    heartbeats_.beat(hb_ppm_, monotonic_ns());
    ++fig.cycles;
    if (!scope) {
      scope.emplace();
    }
  }
  fig.allocations = scope ? scope->allocations() : 0;
  report_.ppm_loop = loop.stats();
}

void Pipeline::log_main() {
  const double rate = config_.telemetry.rate_hz > 0 ? config_.telemetry.rate_hz : 10.0;
  const auto telemetry_period = static_cast<std::int64_t>(1e9 / rate);
  std::int64_t last_sent = 0;
  while (!stop_log_.load(std::memory_order_acquire)) {
    drain_.drain();
    const std::int64_t now = monotonic_ns();
    if (telemetry_ && now - last_sent >= telemetry_period && telemetry_box_.refresh()) {
      last_sent = now;
      telemetry_->send(telemetry_box_.latest(), now);
    }
    heartbeats_.beat(hb_log_, now);
    sleep_for_ns(20 * kNsPerMs);
  }
  drain_.drain();
  report_.log_written = drain_.written();
  report_.log_dropped = drain_.dropped_full() + drain_.dropped_rate_limited();
}

}  // namespace deckhand::pipeline
