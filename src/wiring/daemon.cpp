#include "wiring/daemon.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "companion/autopilot_link.h"
#include "companion/companion_stages.h"
#include "core/clock.h"
#include "core/log.h"
#include "core/rt_thread.h"
#include "drivers/mavlink/make_link.h"
#include "drivers/systemd/sd_notify.h"
#include "geometry/camera_file.h"
#include "pipeline/dry_run.h"
#include "pipeline/pipeline.h"
#include "recording/recorder.h"
#include "recording/taps.h"
#include "replay/estimator_factory.h"
#include "replay/sidecars.h"
#include "targets/target_file.h"
#include "wiring/run_checks.h"
#include "wiring/sink_factory.h"
#include "wiring/telemetry_udp.h"

namespace deckhand::wiring {
namespace {

// Points stderr (the log drain's stream) at `path`; dup2 is atomic, so the drain thread never
// sees a closed descriptor.
void open_log_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    log_now(LogLevel::kWarning,
            "deckhand run: cannot open log file " + path + ": " + std::strerror(errno));
    return;
  }
  ::dup2(fd, STDERR_FILENO);
  ::close(fd);
}

struct Built {
  // Companion mode ([autopilot] enabled): the link to the autopilot, run by dh-imu. Declared
  // first so that it outlives the sources and taps that use it.
  std::unique_ptr<companion::ByteLink> transport;
  std::unique_ptr<companion::AutopilotLink> autopilot;
  std::unique_ptr<companion::SightingTap> tap;
  std::unique_ptr<pipeline::FrameSource> frames;
  std::unique_ptr<pipeline::ImuSource> imu;
  std::shared_ptr<pipeline::ReplayClock> clock;  // dry run: the dump's clock
  std::string description;
};

// Companion mode (docs/autopilot.md): the autopilot's IMU over MAVLink, each pose to it as
// LANDING_TARGET, nothing on the trainer port.
void attach_autopilot(Built& b, const DaemonConfig& c, LogDrain& drain) {
  b.transport = mavlink_link::make_link(c.autopilot.link);
  b.autopilot = std::make_unique<companion::AutopilotLink>(c.autopilot, *b.transport,
                                                           &drain.make_channel("dh-mavlink"));
  b.tap = std::make_unique<companion::SightingTap>(*b.autopilot);
  b.imu = std::make_unique<companion::MavlinkImuSource>(*b.autopilot);
  b.description += ", autopilot " + c.autopilot.link.text + " (LANDING_TARGET " +
                   to_string(c.autopilot.landing_target) + ", no PPM)";
}

// Dry run: the dump's sources, already built (and checked) by prepare_run().
Built build_dry_run(const RunOptions& o, RunPlan& plan) {
  Built b;
  b.description = "dry run of " + *o.dry_run_dump + " (" +
                  std::to_string(plan.dump_frames->frame_count()) + " frames, IMU " +
                  plan.dump_imu->name() + ")";
  b.clock = plan.dump_frames->clock();
  b.frames = std::move(plan.dump_frames);
  b.imu = std::move(plan.dump_imu);
  return b;
}

// A flight: the devices (prepare_run() has checked everything short of opening them).
Built build_hardware(const DaemonConfig& c, const CameraFile& camera) {
  Built b;
  b.frames = make_camera_source(c, camera);
  b.description = "camera " + c.camera.device;
  if (!c.autopilot.enabled) {  // companion mode: the IMU comes with the autopilot link
    b.imu = make_imu_source(c.imu);
    b.description += ", IMU " + c.imu.device;
  }
  return b;
}

// [depth] enabled: the range camera into dh-depth. A dry run plays DUMP.depth (what
// `deckhand render --depth-camera` writes) on the main dump's clock (prepare_run() built it);
// otherwise V4L2 capture.
std::string attach_depth(pipeline::Pipeline& pipe, const DaemonConfig& c, const RunOptions& o,
                         RunPlan& plan) {
  const DepthCamera& depth = *plan.depth_camera;
  std::unique_ptr<pipeline::FrameSource> frames;
  std::string what;
  if (o.dry_run_dump) {
    what = *o.dry_run_dump + ".depth";
    frames = std::move(plan.dump_depth);
  } else {
    frames = make_depth_source(c.depth.capture, depth);
    what = c.depth.capture.device;
  }
  const auto* h = std::get_if<HMarkerTarget>(&plan.target.target);
  pipe.set_depth(std::move(frames),
                 std::make_unique<tof::DeckTracker>(
                     depth, CameraMount::spec_default(),
                     h != nullptr ? std::optional<HMarkerTarget>(*h) : std::nullopt));
  return ", depth " + what + " (" + depth.model.name() + ")";
}

}  // namespace

int run_daemon(const RunOptions& o) {
  // Signals first, so every thread started below inherits the mask and only sigtimedwait here
  // sees them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  if (o.log_file) {
    open_log_file(*o.log_file);
  }

  // Everything short of opening a device, exactly as --check-config checks it.
  RunPlan plan = prepare_run(o);
  for (const std::string& w : plan.warnings) {
    log_now(LogLevel::kWarning, "deckhand run: " + w);
  }
  DaemonConfig& config = plan.config;
  const CameraFile& camera = plan.camera;
  const bool dry = o.dry_run_dump.has_value();
  pipeline::PipelineOptions popt;
  popt.auto_engage = o.auto_engage || dry;
  if (config.realtime.lock_memory) {
    lock_process_memory();  // one warning when not permitted; the flight modes know
  }
  Built b = dry ? build_dry_run(o, plan) : build_hardware(config, camera);
  LogDrainOptions lopt;
  lopt.journald_prefix = running_under_journald();
  lopt.burst = config.log.rate_burst;
  lopt.per_second = config.log.rate_per_s;
  lopt.max_level = config.log.level;
  LogDrain drain(lopt, stderr);

  // PPM to the trainer port, or (companion mode) LANDING_TARGET to the autopilot instead.
  const bool companion_mode = config.autopilot.enabled && !dry;
  std::string error;
  std::unique_ptr<pipeline::CommandSink> sink;
  if (companion_mode) {
    attach_autopilot(b, config, drain);
    sink = std::make_unique<companion::NoTrainerSink>();
  } else {
    sink = make_ppm_sink(config.ppm, &error);
  }
  if (!sink) {
    throw std::runtime_error(error);
  }
  // Declared before the pipeline so that it outlives the sources that push into it.
  std::optional<recording::Recorder> recorder;
  if (o.record_dir) {
    recording::RecorderSettings rs;
    rs.out_dir = *o.record_dir;
    rs.name = "flight.raw";
    rs.format = camera.model.pixel_format();
    rs.width = camera.model.width();
    rs.height = camera.model.height();
    std::string cfg_error;
    rs.config_text = replay::read_text_file(o.config_path, &cfg_error).value_or("");
    recorder.emplace(rs);
    b.frames = std::make_unique<recording::RecordingFrameSource>(std::move(b.frames), *recorder);
    b.imu = std::make_unique<recording::RecordingImuSource>(std::move(b.imu), *recorder);
    b.description += ", recording to " + recorder->dump_path();
  }

  pipeline::Pipeline pipe(
      config, popt, std::move(plan.estimator), std::move(b.frames), std::move(b.imu),
      std::move(sink), drain,
      config.telemetry.enabled ? std::make_unique<UdpTelemetrySink>(config.telemetry) : nullptr);
  if (b.tap) {
    pipe.set_pose_tap(b.tap.get());
  }
  if (config.depth.enabled) {
    b.description += attach_depth(pipe, config, o, plan);
  }
  if (config.can.enabled) {
    pipe.set_range(make_range_source(config.can));
    b.description += ", DroneCAN " + config.can.iface;
  }
  if (config.pilot.enabled) {  // the pilot's switches, not --auto-engage, from now on
    pipe.set_pilot(make_pilot_source(config.pilot));
    b.description += ", pilot receiver " + config.pilot.device;
  }
  SdNotifier notifier;
  pipe.start();
  const RealtimeReport rt = realtime_report();
  log_now(LogLevel::kNotice, "deckhand run: " + b.description +
                                 (companion_mode ? "" : ", PPM " + config.ppm.device) +
                                 (rt.all_threads_realtime ? "" : " (no real-time scheduling)"));
  notifier.ready();
  notifier.status("running: " + b.description);

  // Supervisor: ping the watchdog only while every thread beats.
  const std::int64_t start_ns = monotonic_ns();
  const std::int64_t ping_ns =
      notifier.watchdog_usec() > 0 ? notifier.watchdog_usec() * 1000 / 2 : kNsPerS;
  std::int64_t last_ping = 0;
  std::int64_t finished_at = 0;
  int stale_reported = -1;
  const char* why = "duration reached";
  for (;;) {
    const timespec wait{0, 50 * 1'000'000L};
    const int sig = sigtimedwait(&signals, nullptr, &wait);
    if (sig == SIGTERM || sig == SIGINT) {
      why = sig == SIGTERM ? "SIGTERM" : "SIGINT";
      break;
    }
    if (sig == SIGHUP) {
      if (o.log_file) {
        open_log_file(*o.log_file);
      }
      log_now(LogLevel::kNotice, "deckhand run: SIGHUP, log reopened");
      continue;
    }
    const std::int64_t now = monotonic_ns();
    const int stale = pipe.heartbeats().first_stale(now);
    if (stale < 0 && now - last_ping >= ping_ns) {
      notifier.watchdog();
      last_ping = now;
    }
    if (stale >= 0 && stale != stale_reported) {
      log_now(LogLevel::kWarning, "deckhand run: thread " +
                                      pipe.heartbeats().name(static_cast<std::size_t>(stale)) +
                                      " is not beating: watchdog withheld");
    }
    stale_reported = stale;
    if (o.duration_s > 0 && static_cast<double>(now - start_ns) * 1e-9 >= o.duration_s) {
      break;
    }
    if (o.duration_s <= 0 && pipe.source_finished()) {
      if (finished_at == 0) {
        finished_at = now;
      } else if (now - finished_at > 500 * kNsPerMs) {
        why = "dump finished";
        break;
      }
    }
  }
  notifier.stopping();
  const bool failsafe = pipe.request_failsafe();
  pipe.stop();
  std::printf("deckhand run: stopped (%s); PPM failsafe %s\n%s", why,
              failsafe ? "sent" : "NOT confirmed", pipeline::format_report(pipe.report()).c_str());
  if (recorder) {
    recorder->stop();
    const recording::RecorderStats rst = recorder->stats();
    std::printf(
        "recording %s: frames_written=%llu frames_dropped=%llu imu_written=%llu "
        "imu_dropped=%llu%s%s\n",
        recorder->dump_path().c_str(), static_cast<unsigned long long>(rst.frames_written),
        static_cast<unsigned long long>(rst.frames_dropped),
        static_cast<unsigned long long>(rst.imu_written),
        static_cast<unsigned long long>(rst.imu_dropped), recorder->error() ? " error: " : "",
        recorder->error().value_or("").c_str());
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace deckhand::wiring
