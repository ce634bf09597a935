#include "config/daemon_config.h"

#include <algorithm>

namespace deckhand {

const char* thread_role_name(ThreadRole role) noexcept {
  switch (role) {
    case ThreadRole::kPpm: return "ppm";
    case ThreadRole::kEstimator: return "estimator";
    case ThreadRole::kCapture: return "capture";
    case ThreadRole::kImu: return "imu";
    case ThreadRole::kVision: return "vision";
    case ThreadRole::kTelemetry: return "telemetry";
    case ThreadRole::kLog: return "log";
    case ThreadRole::kDepth: return "depth";
    case ThreadRole::kCan: return "can";
    case ThreadRole::kPilot: return "pilot";
  }
  return "?";
}

ThreadSpec default_thread_spec(ThreadRole role) {
  // priority, cpu: the Atom Z530 has one core with two hyper-threads, the ARM boards 4 cores;
  // defaults keep vision off CPU 0, where the kernel's interrupt threads usually live.
  ThreadSpec s;
  s.name = std::string("dh-") + thread_role_name(role);
  switch (role) {
    case ThreadRole::kPpm:
      s.priority = 80;
      s.cpu = -1;
      s.stack_bytes = 128 * 1024;
      break;
    case ThreadRole::kEstimator:
      s.priority = 70;
      s.cpu = -1;
      s.stack_bytes = 256 * 1024;
      break;
    case ThreadRole::kCapture:
      s.priority = 60;
      s.cpu = -1;
      s.stack_bytes = 128 * 1024;
      break;
    case ThreadRole::kImu:
      s.priority = 65;
      s.cpu = -1;
      s.stack_bytes = 128 * 1024;
      break;
    case ThreadRole::kVision:
      s.priority = 50;
      s.cpu = -1;
      s.stack_bytes = 512 * 1024;
      break;
    case ThreadRole::kTelemetry:
      s.priority = 0;
      s.cpu = -1;
      s.stack_bytes = 256 * 1024;
      break;
    case ThreadRole::kLog:
      s.priority = 0;
      s.cpu = -1;
      s.stack_bytes = 256 * 1024;
      break;
    case ThreadRole::kDepth:  // capture and plane fit of the range camera (under 1 ms a frame)
      s.priority = 55;
      s.cpu = -1;
      s.stack_bytes = 256 * 1024;
      break;
    case ThreadRole::kCan:  // the DroneCAN node: range in, NodeStatus out
      s.priority = 62;
      s.cpu = -1;
      s.stack_bytes = 128 * 1024;
      break;
    case ThreadRole::kPilot:  // the pilot's receiver: switches and override
      s.priority = 66;
      s.cpu = -1;
      s.stack_bytes = 128 * 1024;
      break;
  }
  return s;
}

DaemonConfig default_daemon_config() {
  DaemonConfig c;
  for (ThreadRole r : kAllThreadRoles) {
    c.threads.push_back(default_thread_spec(r));
  }
  return c;
}

namespace {

LogLevel parse_level(const std::string& s) {
  if (s == "error")
    return LogLevel::kError;
  if (s == "warning")
    return LogLevel::kWarning;
  if (s == "notice")
    return LogLevel::kNotice;
  if (s == "debug")
    return LogLevel::kDebug;
  return LogLevel::kInfo;
}

}  // namespace

DaemonConfig read_daemon_config(TableReader& root) {
  DaemonConfig c = default_daemon_config();
  c.source = root.source();
  if (auto rt = root.optional_table("realtime")) {
    c.realtime.lock_memory = rt->boolean_or("lock_memory", c.realtime.lock_memory);
    c.realtime.bench_mode = rt->boolean_or("bench_mode", c.realtime.bench_mode);
    rt->finish();
  }
  if (auto log = root.optional_table("log")) {
    c.log.level = parse_level(
        log->choice_or("level", "info", {"error", "warning", "notice", "info", "debug"}));
    c.log.rate_burst = static_cast<int>(log->integer_or("rate_burst", c.log.rate_burst, 1, 10000));
    c.log.rate_per_s = log->number_or("rate_per_s", c.log.rate_per_s, 0.01, 10000.0);
    log->finish();
  }
  if (auto threads = root.optional_table("threads")) {
    for (ThreadRole r : kAllThreadRoles) {
      auto t = threads->optional_table(thread_role_name(r));
      if (!t) {
        continue;
      }
      ThreadSpec& s = c.threads[static_cast<std::size_t>(r)];
      s.priority = static_cast<int>(t->integer_or("priority", s.priority, 0, 99));
      s.cpu = static_cast<int>(t->integer_or("cpu", s.cpu, -1, 1023));
      s.stack_bytes =
          static_cast<std::size_t>(t->integer_or(
              "stack_kib", static_cast<std::int64_t>(s.stack_bytes / 1024), 64, 65536)) *
          1024;
      t->finish();
    }
    threads->finish();
  }
  if (auto camera = root.optional_table("camera")) {
    c.camera = read_camera_config(*camera);
  }
  if (auto target = root.optional_table("target")) {
    c.target.model_origin = target->origin("model");
    c.target.model_path = target->resolve_path(target->string("model"));
    target->finish();
  }
  if (auto depth = root.optional_table("depth")) {
    c.depth = read_depth_config(*depth);
  }
  if (auto pilot = root.optional_table("pilot")) {
    c.pilot = flight::read_pilot_config(*pilot);
  }
  // Estimator, control loops, flight modes, telemetry (readers in their areas, inline).
  if (auto t = root.optional_table("ekf")) {
    c.ekf = read_ekf_config(*t);
  }
  if (auto t = root.optional_table("control")) {
    c.control = read_control_config(*t);
  }
  if (auto t = root.optional_table("flight")) {
    c.flight = read_flight_config(*t);
  }
  if (auto t = root.optional_table("deck_motion")) {
    c.deck_motion = read_deck_motion_config(*t);
  }
  if (auto t = root.optional_table("telemetry")) {
    c.telemetry = read_telemetry_config(*t);
  }
  if (auto ppm = root.optional_table("ppm")) {
    c.ppm = read_ppm_config(*ppm);
  }
  // Serial IMU and DroneCAN (readers in src/imu and src/dronecan, inline).
  if (auto imu = root.optional_table("imu")) {
    c.imu = imu::read_imu_config(*imu);
  }
  if (auto can = root.optional_table("can")) {
    c.can = dronecan::read_can_config(*can);
  }
  // Companion mode (src/telemetry/autopilot_config.h): the autopilot's IMU, no PPM.
  if (auto ap = root.optional_table("autopilot")) {
    c.autopilot = read_autopilot_config(*ap);
  }
  if (c.autopilot.enabled != (c.imu.protocol == imu::ImuProtocol::kMavlink)) {
    throw ConfigError(c.source + ": " +
                      (c.autopilot.enabled
                           ? std::string("[autopilot] enabled needs [imu] protocol = \"mavlink\" "
                                         "(companion mode takes the autopilot's IMU)")
                           : std::string("[imu] protocol = \"mavlink\" needs [autopilot] "
                                         "enabled = true (the link it reads)")));
  }
  apply_companion_mode(c);
  root.finish();
  return c;
}

void apply_companion_mode(DaemonConfig& c) noexcept {
  if (c.autopilot.enabled) {
    c.ekf.init_velocity_sigma_m_s =
        std::max(c.ekf.init_velocity_sigma_m_s, c.autopilot.ekf_init_velocity_sigma_m_s);
  }
}

DaemonConfig load_daemon_config(const std::string& path) {
  TomlDocument doc = TomlDocument::load(path);
  TableReader root = doc.root();
  return read_daemon_config(root);
}

}  // namespace deckhand
