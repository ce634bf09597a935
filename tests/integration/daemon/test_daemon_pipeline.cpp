// The whole daemon pipeline in-process on a rendered MT-1 dump: dump frames at their capture
// times → moiré estimator → EKF (simulated hover IMU) → flight modes → controller → PpmSender →
// file emitter, on the real pipeline threads. Checks that poses reach the EKF, sticks reach the
// PPM file, no RT thread allocates after start-up, and the failsafe request puts the PPM output
// to its failsafe frame before shutdown.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <set>
#include <string>
#include <thread>

#include "config/daemon_config.h"
#include "core/alloc_counter.h"
#include "core/clock.h"
#include "pipeline/dry_run.h"
#include "pipeline/pipeline.h"
#include "replay/estimator_factory.h"
#include "telemetry/mavlink.h"
#include "tests/integration/daemon/daemon_fixture.h"
#include "wiring/sink_factory.h"
#include "wiring/telemetry_udp.h"

namespace deckhand {
namespace {

constexpr double kFailsafeUs = 1234.0;
const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/daemon_fixture";

TEST(DaemonPipeline, DumpToPpmFileWithoutAllocationAndFailsafeOnStop) {
  ASSERT_TRUE(allocation_counter_active());
  const std::string dump = test::hover_dump(kDir);
  DaemonConfig config = load_daemon_config(test::kDaemonConfig);
  config.realtime.bench_mode = true;
  config.flight.lock_time_s = 0.2;  // reach HOVER early even when a sanitizer slows vision
  config.ppm.emitter = PpmEmitterKind::kFile;
  config.ppm.device = kDir + "/pipeline.ppm.csv";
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
  config.telemetry.enabled = true;
  config.telemetry.udp_host = "127.0.0.1";
  config.telemetry.udp_port = ntohs(addr.sin_port);
  const CameraFile camera = load_camera_file(test::kDaemonCamera);
  const TargetFile target = load_target_file(test::kDaemonTarget);

  pipeline::DumpInfo info{dump, camera.model.width(), camera.model.height(),
                          camera.model.pixel_format(), 30.0};
  auto frames = std::make_unique<pipeline::DumpFrameSource>(info);
  ASSERT_EQ(frames->frame_count(), 90u);
  ASSERT_FALSE(frames->warning());
  auto imu = std::make_unique<pipeline::ReplayImuSource>(frames->clock(), config.ekf.imu_rate_hz);
  std::string error;
  std::unique_ptr<pipeline::CommandSink> sink = wiring::make_ppm_sink(config.ppm, &error);
  ASSERT_TRUE(sink) << error;

  std::FILE* log = std::tmpfile();
  LogDrain drain(LogDrainOptions{}, log);
  pipeline::PipelineOptions popt;
  popt.auto_engage = true;
  popt.report_period_ns = kNsPerS;
  pipeline::Pipeline pipe(config, popt, replay::make_estimator(camera, target, {}),
                          std::move(frames), std::move(imu), std::move(sink), drain,
                          std::make_unique<wiring::UdpTelemetrySink>(config.telemetry));
  pipe.start();
  const std::int64_t deadline = monotonic_ns() + 60 * kNsPerS;
  while (!pipe.source_finished() && monotonic_ns() < deadline) {
    EXPECT_LT(pipe.heartbeats().first_stale(monotonic_ns()), 0) << "a thread stopped beating";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(pipe.source_finished());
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
  std::fclose(log);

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

}  // namespace
}  // namespace deckhand
