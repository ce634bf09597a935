// The whole daemon pipeline in-process on a rendered MT-1 dump: dump frames at their capture
// times → moiré estimator → EKF (simulated hover IMU) → flight modes → controller → PpmSender →
// file emitter, on the real pipeline threads. Checks that poses reach the EKF, sticks reach the
// PPM file, no RT thread allocates after start-up, and the failsafe request puts the PPM output
// to its failsafe frame before shutdown.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "config/daemon_config.h"
#include "core/alloc_counter.h"
#include "core/clock.h"
#include "drivers/serial/serial_port.h"
#include "pipeline/dry_run.h"
#include "pipeline/pipeline.h"
#include "rc/sbus_codec.h"
#include "replay/estimator_factory.h"
#include "telemetry/mavlink.h"
#include "tests/integration/daemon/daemon_fixture.h"
#include "tests/support/pty_pair.h"
#include "tests/unit/tof/deck_dump.h"
#include "vision/moire/moire_estimator.h"
#include "wiring/sink_factory.h"
#include "wiring/telemetry_udp.h"

namespace deckhand {
namespace {

constexpr double kFailsafeUs = 1234.0;
const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/daemon_fixture";

// What every test here sets up: the shipped config on the bench with the PPM going to a file,
// the camera and target files, a log drain into a temporary file, and — build() — the pipeline
// over a dump played on its own clock with a simulated hover IMU. Adjust `config` before build().
struct Rig {
  Rig(const std::string& camera_path, const std::string& target_path, const std::string& ppm_name)
      : camera(load_camera_file(camera_path)), target(load_target_file(target_path)) {
    config.realtime.bench_mode = true;
    config.ppm.emitter = PpmEmitterKind::kFile;
    config.ppm.device = kDir + "/" + ppm_name;
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  // Null, with the failure recorded, when the dump or the PPM file cannot be used.
  std::unique_ptr<pipeline::Pipeline> build(
      const std::string& dump, const pipeline::PipelineOptions& options = engaged(),
      std::unique_ptr<pipeline::TelemetrySink> telemetry = {}) {
    const pipeline::DumpInfo info{dump, camera.model.width(), camera.model.height(),
                                  camera.model.pixel_format(), 30.0};
    auto frames = std::make_unique<pipeline::DumpFrameSource>(info);
    if (frames->warning()) {
      ADD_FAILURE() << frames->warning()->text();
      return nullptr;
    }
    frame_count = frames->frame_count();
    clock = frames->clock();
    std::unique_ptr<pipeline::ImuSource> imu =
        std::make_unique<pipeline::ReplayImuSource>(clock, config.ekf.imu_rate_hz);
    if (wrap_imu) {
      imu = wrap_imu(std::move(imu));
    }
    std::string error;
    std::unique_ptr<pipeline::CommandSink> sink = wiring::make_ppm_sink(config.ppm, &error);
    if (!sink) {
      ADD_FAILURE() << error;
      return nullptr;
    }
    std::unique_ptr<PoseEstimator> estimator = replay::make_estimator(camera, target, {});
    if (wrap_estimator) {
      estimator = wrap_estimator(std::move(estimator));
    }
    return std::make_unique<pipeline::Pipeline>(config, options, std::move(estimator),
                                                std::move(frames), std::move(imu), std::move(sink),
                                                drain, std::move(telemetry));
  }
  static pipeline::PipelineOptions engaged() {
    pipeline::PipelineOptions o;
    o.auto_engage = true;
    return o;
  }
  // Everything the log drain wrote so far.
  std::string logged() {
    std::fflush(log.get());
    std::rewind(log.get());
    std::string text;
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, log.get())) > 0) {
      text.append(buf, n);
    }
    return text;
  }

  DaemonConfig config = load_daemon_config(test::kDaemonConfig);
  CameraFile camera;
  TargetFile target;
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, FileCloser> log{std::tmpfile()};  // outlives the drain
  LogDrain drain{LogDrainOptions{}, log.get()};
  std::shared_ptr<pipeline::ReplayClock> clock;  // the dump's, after build()
  std::uint64_t frame_count = 0;                 // the dump's, after build()
  // Set before build() to put something between the simulated IMU and dh-imu.
  std::function<std::unique_ptr<pipeline::ImuSource>(std::unique_ptr<pipeline::ImuSource>)>
      wrap_imu;
  // Set before build() to put something around the pose estimator.
  std::function<std::unique_ptr<PoseEstimator>(std::unique_ptr<PoseEstimator>)> wrap_estimator;
};

// Starts the pipeline and waits until its dump has played out (a minute at most), checking that
// every thread keeps beating; `tick` runs on each 20 ms turn. True when the dump finished.
bool play_to_end(pipeline::Pipeline& pipe, const std::function<void()>& tick = {}) {
  pipe.start();
  const std::int64_t deadline = monotonic_ns() + 60 * kNsPerS;
  while (!pipe.source_finished() && monotonic_ns() < deadline) {
    EXPECT_LT(pipe.heartbeats().first_stale(monotonic_ns()), 0) << "a thread stopped beating";
    if (tick) {
      tick();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return pipe.source_finished();
}

TEST(DaemonPipeline, DumpToPpmFileWithoutAllocationAndFailsafeOnStop) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "pipeline.ppm.csv");
  DaemonConfig& config = rig.config;
  config.flight.lock_time_s = 0.2;  // reach HOVER early even when a sanitizer slows vision
  config.ppm.failsafe_mode = PpmFailsafeMode::kHold;
  for (PpmChannelLimits& ch : config.ppm.channels) {
    ch.failsafe_us = kFailsafeUs;
  }
  // The ground station: a UDP socket on an ephemeral loopback port.
  const int gcs = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(gcs, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(gcs, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t addr_len = sizeof addr;
  ASSERT_EQ(::getsockname(gcs, reinterpret_cast<sockaddr*>(&addr), &addr_len), 0);
  const int rcvbuf = 4 << 20;
  ::setsockopt(gcs, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  rig.config.telemetry.enabled = true;
  rig.config.telemetry.udp_host = "127.0.0.1";
  rig.config.telemetry.udp_port = ntohs(addr.sin_port);
  pipeline::PipelineOptions popt = Rig::engaged();
  popt.report_period_ns = kNsPerS;
  auto built = rig.build(dump, popt, std::make_unique<wiring::UdpTelemetrySink>(config.telemetry));
  ASSERT_TRUE(built);
  ASSERT_EQ(rig.frame_count, 90u);
  pipeline::Pipeline& pipe = *built;
  ASSERT_TRUE(play_to_end(pipe));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(pipe.request_failsafe());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // a few failsafe frames
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);

  // Frames and poses went through.
  EXPECT_EQ(r.frames_captured, 90u) << text;
  EXPECT_GT(r.frames_processed, 0u) << text;
  EXPECT_GT(r.poses_ok, r.frames_processed / 2) << text;
  EXPECT_GT(r.imu_samples, 100u) << text;
  EXPECT_EQ(r.inputs.imu_rejected, 0u) << text;
  EXPECT_GE(r.fusion.initialisations, 1u) << text;
  EXPECT_GT(r.fusion.vision_accepted, 0u) << text;
  EXPECT_GT(r.capture_to_pose.count(), 0u) << text;
  EXPECT_GT(r.capture_to_control.count(), 0u) << text;
  // The flight machine engaged and flew: sticks reached the PPM thread.
  EXPECT_GT(r.commands_valid, 0u) << text;
  EXPECT_GT(r.ppm_command_frames, 0u) << text;
  EXPECT_GT(r.control_to_ppm.count(), 0u) << text;
  EXPECT_GT(r.ppm_failsafe_frames, 0u) << text;
  EXPECT_EQ(r.frames_held_at_exit, 0u) << "a frame buffer leaked\n" << text;
  // Zero heap allocations on every RT thread after its first cycle.
  EXPECT_EQ(r.capture.allocations, 0u) << text;
  EXPECT_EQ(r.vision.allocations, 0u) << text;
  EXPECT_EQ(r.imu.allocations, 0u) << text;
  EXPECT_EQ(r.estimator.allocations, 0u) << text;
  EXPECT_EQ(r.ppm.allocations, 0u) << text;
  EXPECT_GT(r.estimator.cycles, 10u) << text;
  EXPECT_GT(r.ppm.cycles, 10u) << text;

  // The PPM file: commanded frames (not failsafe) before, failsafe frames at the end.
  const auto ppm = test::ppm_frames(config.ppm.device);
  ASSERT_FALSE(ppm.empty());
  std::size_t commanded = 0;
  for (const auto& [frame, widths] : ppm) {
    ASSERT_GE(widths.size(), 4u);
    if (std::abs(widths[2] - kFailsafeUs) > 0.5) {  // channel 3 (T): collective
      ++commanded;
      EXPECT_GT(widths[2], 1000.0 - 0.5);
      EXPECT_LT(widths[2], 2000.0 + 0.5);
    }
  }
  EXPECT_GT(commanded, 0u) << "no stick command reached the PPM file\n" << text;
  const std::vector<double>& last = ppm.rbegin()->second;
  for (int ch = 0; ch < 4; ++ch) {
    EXPECT_NEAR(last[static_cast<std::size_t>(ch)], kFailsafeUs, 0.5) << "channel " << ch;
  }

  // MAVLink v2 datagrams reached the ground station, each a whole frame with a good checksum.
  std::set<std::uint32_t> ids;
  std::uint8_t buf[512];
  ssize_t n;
  std::size_t datagrams = 0;
  while ((n = ::recv(gcs, buf, sizeof buf, MSG_DONTWAIT)) > 0) {
    ++datagrams;
    ASSERT_GE(n, 12);
    ASSERT_EQ(buf[0], telemetry::kMagicV2);
    const std::size_t len = buf[1];
    ASSERT_EQ(static_cast<std::size_t>(n), 10 + len + 2);
    const std::uint32_t id = buf[7] | (buf[8] << 8) | (buf[9] << 16);
    ids.insert(id);
    std::uint8_t extra = 0;
    for (const auto& msg :
         {telemetry::kHeartbeat, telemetry::kAttitude, telemetry::kLocalPositionNed,
          telemetry::kLandingTarget, telemetry::kStatusText}) {
      if (msg.id == id) {
        extra = msg.crc_extra;
      }
    }
    std::uint16_t crc = telemetry::crc_mcrf4xx({buf + 1, 9 + len});
    crc = telemetry::crc_mcrf4xx({&extra, 1}, crc);
    EXPECT_EQ(crc, buf[10 + len] | (buf[11 + len] << 8)) << "message " << id;
  }
  ::close(gcs);
  EXPECT_GT(datagrams, 10u);
  for (std::uint32_t id : {0u, 30u, 32u, 149u, 253u}) {
    EXPECT_TRUE(ids.count(id)) << "no MAVLink message " << id;
  }
}

// Issue 11 in the daemon: an H-1 dump with its depth dump on one clock, dh-depth fitting the
// deck in each depth frame (the region from the marker poses dh-vision publishes), the planes
// fused by the EKF — with no allocation on dh-depth after its first frame.
// A vision stage slower than the camera: 120 ms a frame at 30 fps. Each turn takes the newest
// frame; the ones it never took went back to the pool (counted dropped), so the frames it sees
// climb by more than one at a time, none twice or out of order, and every frame is accounted for.
// A PoseEstimator around another, forwarding everything; tests override what they watch.
class ForwardingEstimator : public PoseEstimator {
 public:
  explicit ForwardingEstimator(std::unique_ptr<PoseEstimator> inner) : inner_(std::move(inner)) {}
  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override {
    return inner_->process(image, frame, t_capture_ns);
  }
  void set_attitude_hint(const EulerZyx& a, std::int64_t t_ns) override {
    inner_->set_attitude_hint(a, t_ns);
  }
  bool wants_attitude_hint() const override { return inner_->wants_attitude_hint(); }
  void reset() override { inner_->reset(); }
  std::span<const std::string_view> extra_column_names() const override {
    return inner_->extra_column_names();
  }
  std::span<const std::string_view> stage_names() const override { return inner_->stage_names(); }
  std::string_view name() const override { return inner_->name(); }

 private:
  std::unique_ptr<PoseEstimator> inner_;
};

class SlowEstimator final : public ForwardingEstimator {
 public:
  using ForwardingEstimator::ForwardingEstimator;
  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override {
    if (seen_count < seen.size()) {
      seen[seen_count++] = frame;
    }
    const timespec ts{0, 120'000'000};
    ::nanosleep(&ts, nullptr);
    return ForwardingEstimator::process(image, frame, t_capture_ns);
  }

  std::array<std::uint64_t, 128> seen{};  // written by dh-vision, read after stop()
  std::size_t seen_count = 0;
};

TEST(DaemonPipeline, SlowVisionTakesTheNewestFrameNotABacklog) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "slow.ppm.csv");
  SlowEstimator* slow = nullptr;
  rig.wrap_estimator = [&slow](std::unique_ptr<PoseEstimator> inner) {
    auto s = std::make_unique<SlowEstimator>(std::move(inner));
    slow = s.get();
    return std::unique_ptr<PoseEstimator>(std::move(s));
  };
  auto built = rig.build(dump);
  ASSERT_TRUE(built);
  ASSERT_NE(slow, nullptr);
  pipeline::Pipeline& pipe = *built;
  ASSERT_TRUE(play_to_end(pipe));
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  EXPECT_EQ(r.frames_captured, 90u) << text;
  EXPECT_GT(r.frames_dropped, 0u) << text;
  EXPECT_LE(r.frames_processed + r.frames_dropped, r.frames_captured) << text;
  EXPECT_GE(r.frames_processed + r.frames_dropped + 1, r.frames_captured) << text;
  ASSERT_EQ(slow->seen_count, r.frames_processed) << text;
  std::size_t jumps = 0;
  for (std::size_t i = 1; i < slow->seen_count; ++i) {
    EXPECT_GT(slow->seen[i], slow->seen[i - 1])
        << "frame " << slow->seen[i] << " after " << slow->seen[i - 1];
    jumps += slow->seen[i] > slow->seen[i - 1] + 1 ? 1 : 0;
  }
  EXPECT_GT(jumps, 0u) << text;
  EXPECT_EQ(r.vision.allocations, 0u) << text;
  EXPECT_EQ(r.frames_held_at_exit, 0u) << "a frame buffer leaked\n" << text;
}

TEST(DaemonPipeline, RangeCameraPlanesReachTheEkfWithoutAllocation) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = tof::test::deck_dump(kDir, "deck_hover.raw", 45, 1.2, 1.2, true);
  Rig rig(tof::test::kPelican, tof::test::kH1, "deck.ppm.csv");
  // Under a sanitizer an H frame takes 0.25–0.3 s, past the shipped 0.25 s fusion window: the
  // filter would never be initialised and every plane would count invalid.
  rig.config.ekf.history_s = 1.0;
  const DepthCamera depth = load_depth_camera_file(tof::test::kPmd);
  auto built = rig.build(dump);
  ASSERT_TRUE(built);
  pipeline::Pipeline& pipe = *built;
  pipeline::DumpInfo dinfo{dump + ".depth", depth.model.width(), depth.model.height(),
                           depth.pixel_format(), 30.0};
  auto depth_frames = std::make_unique<pipeline::DumpFrameSource>(dinfo, 6, rig.clock);
  ASSERT_EQ(depth_frames->frame_count(), 45u);
  ASSERT_FALSE(depth_frames->warning());
  // Under qemu-user or a sanitizer vision lags by a third of a second, past the tracker's 100 ms
  // (its poses would all be "stale" and the window used): what is checked here is that the
  // poses reach dh-depth, so the test accepts older ones.
  tof::DeckTrackerSettings tracker;
  tracker.marker_max_age_ns = 2 * kNsPerS;
  pipe.set_depth(std::move(depth_frames), std::make_unique<tof::DeckTracker>(
                                              depth, CameraMount::spec_default(),
                                              std::get<HMarkerTarget>(rig.target.target), tracker));
  ASSERT_TRUE(play_to_end(pipe));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  std::printf("%s", text.c_str());
  EXPECT_EQ(r.depth_frames, 45u) << text;
  EXPECT_GE(r.deck_planes, 40u) << text;
  EXPECT_GT(r.deck_from_marker, 0u) << text;  // dh-vision's poses reached dh-depth
  EXPECT_EQ(r.deck_dropped, 0u) << text;
  EXPECT_GT(r.poses_ok, 0u) << text;
  EXPECT_GE(r.fusion.initialisations, 1u) << text;
  // Planes before the filter's first vision fix are counted invalid; after it, accepted (a
  // third of the 45 at least, as a sanitizer's first pose may come 0.6 s late).
  EXPECT_GE(r.fusion.deck_accepted, 15u) << text;
  EXPECT_EQ(r.fusion.deck_rejected, 0u) << text;
  EXPECT_EQ(r.depth.allocations, 0u) << text;
  EXPECT_EQ(r.vision.allocations, 0u) << text;
  EXPECT_EQ(r.estimator.allocations, 0u) << text;
  EXPECT_NE(text.find("depth: frames=45"), std::string::npos) << text;
  EXPECT_NE(text.find("dh-depth"), std::string::npos) << text;
}

// A rangefinder on dh-can (issue 8: the DroneCAN range into the estimator thread): readings
// reach the EKF's range update, the daemon's health reaches the source for its NodeStatus, and
// dh-can allocates nothing after its first cycle. The source is a scripted laser 0.6 m over the
// hover dump's target, read every 20 ms (the wait is the source's own, as a socket's would be).
class ScriptedRange final : public pipeline::RangeSource {
 public:
  std::size_t poll(std::span<est::RangeSample> out, const pipeline::LinkHealth& health,
                   int /*timeout_ms*/) noexcept override {
    if (health.imu_ok) {
      saw_imu_ok.store(true, std::memory_order_relaxed);
    }
    if (health.vision_ok) {
      saw_vision_ok.store(true, std::memory_order_relaxed);
    }
    const timespec ts{0, 20'000'000};
    ::nanosleep(&ts, nullptr);
    out[0].t_ns = monotonic_ns() - 2'000'000;  // received 2 ms ago
    out[0].distance_m = 0.6;
    out[0].sigma_m = 0.01;
    return 1;
  }
  const char* name() const noexcept override { return "scripted"; }
  std::atomic<bool> saw_imu_ok{false}, saw_vision_ok{false};
};

TEST(DaemonPipeline, RangeReadingsOnDhCanReachTheEkfAndHealthGoesBack) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "range.ppm.csv");
  auto built = rig.build(dump);
  ASSERT_TRUE(built);
  pipeline::Pipeline& pipe = *built;
  auto range = std::make_unique<ScriptedRange>();
  ScriptedRange* probe = range.get();
  pipe.set_range(std::move(range));
  ASSERT_TRUE(play_to_end(pipe));
  EXPECT_TRUE(probe->saw_imu_ok.load());
  EXPECT_TRUE(probe->saw_vision_ok.load());
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  std::printf("%s", text.c_str());
  EXPECT_GT(r.range_samples, 50u) << text;
  EXPECT_EQ(r.range_dropped, 0u) << text;
  EXPECT_GT(r.fusion.range_accepted, 30u) << text;
  EXPECT_EQ(r.fusion.range_rejected, 0u) << text;
  EXPECT_EQ(r.can.allocations, 0u) << text;
  EXPECT_EQ(r.estimator.allocations, 0u) << text;
  EXPECT_NE(text.find("range: samples="), std::string::npos) << text;
  EXPECT_NE(text.find("dh-can"), std::string::npos) << text;
}

// Watches the flight mode where the telemetry sink sits (dh-log) and says when deckhand hovers.
class HoverWatcher final : public pipeline::TelemetrySink {
 public:
  explicit HoverWatcher(std::atomic<bool>& hovering) : hovering_(hovering) {}
  void send(const pipeline::TelemetrySnapshot& s, std::int64_t /*now_ns*/) override {
    if (s.mode == flight::FlightMode::kHover) {
      hovering_.store(true);
    }
  }

 private:
  std::atomic<bool>& hovering_;
};

// An IMU that goes quiet on request, as an unplugged serial IMU does: polls wait out their
// timeout and return nothing.
class QuietableImu final : public pipeline::ImuSource {
 public:
  QuietableImu(std::unique_ptr<pipeline::ImuSource> inner, std::atomic<bool>& quiet)
      : inner_(std::move(inner)), quiet_(quiet) {}
  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override {
    if (!quiet_.load(std::memory_order_relaxed)) {
      return inner_->poll(out, timeout_ms);
    }
    const timespec ts{0, static_cast<long>(timeout_ms) * 1'000'000L};
    ::nanosleep(&ts, nullptr);
    return 0;
  }
  const char* name() const noexcept override { return "quietable"; }

 private:
  std::unique_ptr<pipeline::ImuSource> inner_;
  std::atomic<bool>& quiet_;
};

// An IMU with its own attitude solution (a GX1's 0x31, a MIP unit's Euler angles): level.
class AttitudeImu final : public pipeline::ImuSource {
 public:
  explicit AttitudeImu(std::unique_ptr<pipeline::ImuSource> inner) : inner_(std::move(inner)) {}
  std::size_t poll(std::span<est::ImuSample> out, int timeout_ms) noexcept override {
    const std::size_t n = inner_->poll(out, timeout_ms);
    for (std::size_t i = 0; i < n; ++i) {
      out[i].has_attitude = true;
      out[i].attitude = EulerZyx{0.0, 0.0, 0.4};
    }
    return n;
  }
  const char* name() const noexcept override { return "attitude"; }

 private:
  std::unique_ptr<pipeline::ImuSource> inner_;
};

// Records the hints dh-vision hands the estimator against each frame's capture time.
class HintWatcher final : public ForwardingEstimator {
 public:
  using ForwardingEstimator::ForwardingEstimator;
  VisionMeasurement process(const ImageView& image, std::uint64_t frame,
                            std::int64_t t_capture_ns) override {
    ++frames;
    if (hint_t_ns != 0) {
      ++hinted;
      const std::int64_t gap = std::abs(hint_t_ns - t_capture_ns);
      worst_gap_ns = std::max(worst_gap_ns, gap);
      within_period += gap <= period_ns ? 1 : 0;
      hint_t_ns = 0;
    }
    const VisionMeasurement m = ForwardingEstimator::process(image, frame, t_capture_ns);
    used += (m.flags & moire::kMoireFlagTiltFromImu) != 0 ? 1 : 0;
    return m;
  }
  void set_attitude_hint(const EulerZyx& a, std::int64_t t_ns) override {
    hint_t_ns = t_ns;
    ForwardingEstimator::set_attitude_hint(a, t_ns);
  }

  // Written by dh-vision, read after stop().
  std::int64_t hint_t_ns = 0;
  std::uint64_t frames = 0, hinted = 0, used = 0, within_period = 0;
  std::int64_t worst_gap_ns = 0;
  std::int64_t period_ns = 0;  // the IMU's period, set by the test
};

// dh-imu → dh-vision: each frame is handed the IMU unit's attitude sampled nearest its capture
// (within the IMU's period, whatever vision's lag), the moiré estimator uses it for the coarse
// wraps, and neither thread allocates.
TEST(DaemonPipeline, ImuAttitudeReachesTheMoireEstimatorAtTheCaptureTime) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "hint.ppm.csv");
  rig.wrap_imu = [](std::unique_ptr<pipeline::ImuSource> imu) {
    return std::make_unique<AttitudeImu>(std::move(imu));
  };
  HintWatcher* watch = nullptr;
  rig.wrap_estimator = [&watch](std::unique_ptr<PoseEstimator> inner) {
    auto w = std::make_unique<HintWatcher>(std::move(inner));
    watch = w.get();
    return std::unique_ptr<PoseEstimator>(std::move(w));
  };
  auto built = rig.build(dump);
  ASSERT_TRUE(built);
  ASSERT_NE(watch, nullptr);
  ASSERT_TRUE(watch->wants_attitude_hint());
  watch->period_ns = static_cast<std::int64_t>(1e9 / rig.config.ekf.imu_rate_hz) + 1;
  pipeline::Pipeline& pipe = *built;
  ASSERT_TRUE(play_to_end(pipe));
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  EXPECT_GT(watch->frames, 10u) << text;
  // The first frames may come before the first IMU batch; after that every frame has a hint.
  EXPECT_GE(watch->hinted + 3, watch->frames) << text;
  EXPECT_EQ(r.attitude_hints, watch->hinted) << text;
  EXPECT_NE(text.find("attitude_hints="), std::string::npos) << text;
  // The replay IMU runs at ekf.imu_rate_hz: the nearest sample is within one period, except
  // where dh-vision reaches a frame before dh-imu has published the sample after its capture
  // (a loaded machine: CI saw 6.7 ms once at 200 Hz); the estimator then judges the older
  // sample's age itself. Most frames must still get a sample within the period.
  EXPECT_GE(watch->within_period * 4, watch->hinted * 3)
      << "worst " << watch->worst_gap_ns << " ns\n"
      << text;
  EXPECT_GT(watch->used, watch->hinted / 2) << "the level IMU agrees with the hover dump's board";
  EXPECT_GT(r.poses_ok, r.frames_processed / 2) << text;
  EXPECT_EQ(r.vision.allocations, 0u) << text;
  EXPECT_EQ(r.imu.allocations, 0u) << text;
}

// The IMU dies while deckhand hovers: the flight machine hands the vehicle back to the pilot
// (STANDBY, "IMU lost") within imu_lost_after_s, the PPM output stops carrying commands, every
// thread keeps beating and nothing allocates.
TEST(DaemonPipeline, ImuLossWhileHoveringHandsBackToThePilot) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "imu_loss.ppm.csv");
  std::atomic<bool> hovering{false}, quiet{false};
  rig.wrap_imu = [&](std::unique_ptr<pipeline::ImuSource> imu) {
    return std::make_unique<QuietableImu>(std::move(imu), quiet);
  };
  auto built = rig.build(dump, Rig::engaged(), std::make_unique<HoverWatcher>(hovering));
  ASSERT_TRUE(built);
  pipeline::Pipeline& pipe = *built;
  const bool finished = play_to_end(pipe, [&] {
    if (hovering.load()) {
      quiet.store(true);
    }
  });
  ASSERT_TRUE(finished);
  // Under qemu-user vision lags; give the machine time to hover before the IMU goes.
  for (int i = 0; i < 200 && !hovering.load(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  quiet.store(true);
  const std::int64_t quiet_from = monotonic_ns();
  while (monotonic_ns() - quiet_from < 3 * rig.config.flight.imu_lost_after_s * 1e9) {
    EXPECT_LT(pipe.heartbeats().first_stale(monotonic_ns()), 0) << "a thread stopped beating";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  pipe.stop();
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  ASSERT_TRUE(hovering.load()) << "never reached HOVER\n" << text;
  EXPECT_GT(r.commands_valid, 0u) << text;
  EXPECT_EQ(r.final_mode, flight::FlightMode::kStandby) << text;
  const std::string logged = rig.logged();
  EXPECT_NE(logged.find("-> STANDBY (IMU lost: pilot has control)"), std::string::npos) << logged;
  EXPECT_EQ(r.imu.allocations, 0u) << text;
  EXPECT_EQ(r.estimator.allocations, 0u) << text;
  EXPECT_EQ(r.ppm.allocations, 0u) << text;
}

// The pilot's receiver on dh-pilot (issue 8): SBUS frames written into a pty (the receiver's
// serial port) by a "receiver" thread — arm, then engage, then engage released — drive the
// flight modes through the real SbusPilotSource and PilotInterpreter: deckhand engages and
// flies, and hands back when the switch goes down. No allocation on dh-pilot.
TEST(DaemonPipeline, PilotReceiverArmsEngagesAndHandsBack) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  Rig rig(test::kDaemonCamera, test::kDaemonTarget, "pilot.ppm.csv");
  DaemonConfig& config = rig.config;
  config.flight.lock_time_s = 0.2;
  // qemu-user translates no TCSETS2, so SBUS's 100000 baud cannot be set on a pty there
  // (docs/links.md): then the receiver port is refused and the daemon must never arm or fly.
  bool sbus_settable = false;
  {
    testing::PtyPair probe;
    serial::SerialPort port;
    const serial::SerialStatus st =
        port.open(probe.slave_path().c_str(), serial::SerialSettings::sbus());
    sbus_settable = st == serial::SerialStatus::kOk;
    if (!sbus_settable) {
      ASSERT_EQ(st, serial::SerialStatus::kUnsupportedBaud);
      std::printf(
          "note: 100000 baud cannot be set on this kernel path (qemu-user?): checking that "
          "the daemon stays DISARMED without its pilot receiver\n");
    }
  }
  testing::PtyPair pty;
  ::fcntl(pty.master_fd(), F_SETFL, ::fcntl(pty.master_fd(), F_GETFL) | O_NONBLOCK);
  config.pilot.enabled = true;
  config.pilot.device = pty.slave_path();
  config.pilot.override_threshold = 2.0;  // the fake receiver does not echo deckhand's sticks
  // PipelineOptions::auto_engage (the default here) is ignored: the pilot source decides.
  auto built = rig.build(dump);
  ASSERT_TRUE(built);
  pipeline::Pipeline& pipe = *built;
  pipe.set_pilot(wiring::make_pilot_source(config.pilot));
  std::atomic<bool> stop{false};
  std::atomic<int> phase{0};  // 0 arm only, 1 arm + engage, 2 arm, engage released
  std::thread receiver([&] {
    while (!stop.load()) {
      ChannelFrame f;
      f.count = 8;
      for (auto& w : f.width_ns) {
        w = 1'500'000;
      }
      const int ph = phase.load();
      f.width_ns[4] = 1'900'000;                        // arm (channel 5)
      f.width_ns[5] = ph == 1 ? 1'900'000 : 1'100'000;  // engage (channel 6)
      SbusFrame bytes;
      encode_sbus(f, 0, bytes);
      // Non-blocking and unchecked, as a receiver's UART does not wait for its reader: a frame
      // torn by a full buffer is the decoder's to resynchronise.
      (void)::write(pty.master_fd(), bytes.data(), bytes.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(14));
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  const bool finished = play_to_end(pipe, [&] {
    pty.release_slave();  // once the daemon holds the port (idempotent)
    if (phase.load() == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 0.4) {
      phase.store(1);
    }
  });
  phase.store(2);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  pipe.stop();
  stop.store(true);
  receiver.join();
  ASSERT_TRUE(finished);
  const pipeline::PipelineReport& r = pipe.report();
  const std::string text = pipeline::format_report(r);
  std::printf("%s", text.c_str());
  EXPECT_EQ(r.pilot_thread.allocations, 0u) << text;
  if (!sbus_settable) {
    EXPECT_EQ(r.pilot_frames, 0u) << text;
    EXPECT_EQ(r.commands_valid, 0u) << text;
    EXPECT_EQ(r.final_mode, flight::FlightMode::kDisarmed) << text;
    return;
  }
  EXPECT_GT(r.pilot_frames, 100u) << text;
  EXPECT_EQ(r.pilot.link_losses, 0u) << text;
  EXPECT_GT(r.commands_valid, 0u) << text;  // engaged by the switch and flew
  EXPECT_EQ(r.final_mode, flight::FlightMode::kStandby) << text;
  EXPECT_EQ(r.estimator.allocations, 0u) << text;
  const std::string logged = rig.logged();
  EXPECT_NE(logged.find("DISARMED -> STANDBY (armed)"), std::string::npos) << logged;
  EXPECT_NE(logged.find("STANDBY -> ACQUIRE (engage requested)"), std::string::npos) << logged;
  EXPECT_NE(logged.find("-> STANDBY (engage switch released)"), std::string::npos) << logged;
}

}  // namespace
}  // namespace deckhand
