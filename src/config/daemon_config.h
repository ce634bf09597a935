#pragma once
// The daemon's own settings (config/deckhand.toml). Camera and target files are read by their
// own modules. Value type; reentrant.
#include <iterator>
#include <string>
#include <vector>

#include "config/camera_config.h"
#include "config/ppm_config.h"
#include "config/toml_reader.h"
#include "control/control_config.h"
#include "core/log.h"
#include "core/rt_thread.h"
#include "dronecan/can_config.h"
#include "estimation/deck_config.h"
#include "estimation/ekf_config.h"
#include "flight/flight_config.h"
#include "flight/pilot_config.h"
#include "imu/imu_config.h"
#include "telemetry/autopilot_config.h"
#include "telemetry/telemetry_config.h"

namespace deckhand {

// The pipeline's threads, highest priority first. Why this order: the PPM emitter's deadline is
// the hardest (a late frame is a glitch on the transmitter), the estimator+control loop runs at
// IMU rate and feeds it, capture must dequeue before the driver runs out of buffers, vision is
// the heaviest and may overrun without harming the others, telemetry and the log drain are
// best-effort. The range camera (dh-depth), the DroneCAN node (dh-can) and the pilot's receiver
// (dh-pilot) run only when configured.
enum class ThreadRole {
  kPpm,
  kEstimator,
  kCapture,
  kImu,
  kVision,
  kTelemetry,
  kLog,
  kDepth,
  kCan,
  kPilot,
};
inline constexpr ThreadRole kAllThreadRoles[] = {
    ThreadRole::kPpm,    ThreadRole::kEstimator, ThreadRole::kCapture, ThreadRole::kImu,
    ThreadRole::kVision, ThreadRole::kTelemetry, ThreadRole::kLog,     ThreadRole::kDepth,
    ThreadRole::kCan,    ThreadRole::kPilot};
// DaemonConfig::threads is indexed by role: every role, in order.
static_assert(std::size(kAllThreadRoles) == static_cast<std::size_t>(ThreadRole::kPilot) + 1);
const char* thread_role_name(ThreadRole role) noexcept;
ThreadSpec default_thread_spec(ThreadRole role);

struct RealtimeConfig {
  bool lock_memory = true;
  // Allows arming without SCHED_FIFO / mlockall (bench and simulation only).
  bool bench_mode = false;
};

struct LogConfig {
  LogLevel level = LogLevel::kInfo;
  int rate_burst = 20;
  double rate_per_s = 5.0;
};

// [target]: the landing target the daemon flies to (a target file, config/targets/*.toml);
// `deckhand run --target FILE` overrides it.
struct TargetConfig {
  std::string model_path;    // relative to the daemon file; "" when the config names none
  std::string model_origin;  // "FILE:LINE:COL: target.model"
};

struct DaemonConfig {
  std::string source;  // file it came from, for messages
  RealtimeConfig realtime;
  LogConfig log;
  std::vector<ThreadSpec> threads;  // indexed by ThreadRole
  CameraConfig camera;
  TargetConfig target;  // [target]
  DepthConfig depth;    // [depth]: the range camera (off unless enabled)
  // Estimator, control loops, flight modes, telemetry: structs and readers in their areas.
  EkfConfig ekf;
  ControlConfig control;
  FlightConfig flight;
  DeckMotionConfig deck_motion;  // [deck_motion]: a moving deck (off: the target is still)
  flight::PilotConfig pilot;     // [pilot]: the pilot's receiver (off unless enabled)
  TelemetryConfig telemetry;
  // [ppm]: the trainer-port link (config/ppm_config.h)
  PpmConfig ppm = default_ppm_config();
  imu::ImuConfig imu;       // [imu]  (src/imu/imu_config.h)
  dronecan::CanConfig can;  // [can]  (src/dronecan/can_config.h)
  // [autopilot]: companion mode, LANDING_TARGET to a flight controller instead of PPM
  // (src/telemetry/autopilot_config.h, docs/autopilot.md).
  AutopilotConfig autopilot;
  const ThreadSpec& thread(ThreadRole role) const {
    return threads[static_cast<std::size_t>(role)];
  }
};

DaemonConfig default_daemon_config();
// Reads every section of the daemon file; unknown keys anywhere are errors. Each section's
// struct and reader live in this folder, one file per section, so the daemon's whole parameter
// set is declared in one place.
DaemonConfig load_daemon_config(const std::string& path);
DaemonConfig read_daemon_config(TableReader& root);
// Companion mode's consequences for the rest of the config (read_daemon_config applies it; so
// does whoever turns [autopilot] on afterwards): the EKF's initial velocity σ at least
// [autopilot] ekf_init_velocity_sigma_m_s.
void apply_companion_mode(DaemonConfig& c) noexcept;

}  // namespace deckhand
