#pragma once
// `deckhand run` without the command line: builds the pipeline's sources and sinks from the
// daemon config (V4L2 camera, serial IMU, the [ppm] emitter through PpmSender) or, for
// --dry-run, from a replay dump (dump frames at their .ts.csv times, the dump's .imu.csv or a
// simulated hover IMU, the file emitter), then runs it as the systemd service does: threads
// from [threads.*], READY=1 after start-up, WATCHDOG=1 only while every thread's heartbeat is
// fresh, SIGTERM/SIGINT → PPM failsafe first, then orderly shutdown and the report; SIGHUP →
// reopen the log file.
//
// Thread model: run_daemon() runs on the main thread and owns the signal handling (it blocks
// SIGTERM/SIGINT/SIGHUP in every thread and waits for them with sigtimedwait).
#include <cstdint>
#include <optional>
#include <string>

#include "config/daemon_config.h"

namespace deckhand::wiring {

struct RunOptions {
  std::string config_path = "/etc/deckhand/deckhand.toml";
  std::optional<std::string> dry_run_dump;  // --dry-run DUMP
  std::optional<std::string> camera_path;   // --camera (default: [camera].model)
  std::optional<std::string> target_path;   // --target (required: which target to land on)
  std::optional<std::string> ppm_out;       // --ppm-out (dry run; default DUMP.ppm.csv)
  std::optional<std::string> log_file;      // --log-file (reopened on SIGHUP); default stderr
  double duration_s = 0.0;                  // --duration: stop by itself after S seconds
  bool simulate_imu = false;                // --simulate-imu: ignore DUMP.imu.csv
  bool auto_engage = false;                 // --auto-engage (dry run implies it)
  std::optional<std::string> record_dir;    // --record DIR: frames + IMU + config (SPEC §5)
};

// Exit status 0 after an orderly shutdown; throws ConfigError / std::runtime_error (file and
// reason in the message) when something cannot be set up.
int run_daemon(const RunOptions& options);

}  // namespace deckhand::wiring
