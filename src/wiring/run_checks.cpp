#include "wiring/run_checks.h"

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "core/atomic_output.h"
#include "core/number_text.h"
#include "geometry/camera_plausibility.h"

namespace deckhand::wiring {
namespace {

bool run_file_exists(const std::string& path) {
  return ::access(path.c_str(), F_OK) == 0;
}

// What the checks share: the options, the plan being filled and the config document (for the
// FILE:LINE:COL of a key a refusal is about).
struct RunCheck {
  const RunOptions& o;
  RunPlan& p;
  TomlDocument doc;
  bool dry = false;

  // "FILE:LINE:COL: table.key" (or the table's, or the file's, when they are absent).
  std::string origin(const std::string& table, const std::string& key) const {
    TableReader root = doc.root();
    if (!root.has(table) || !root.table(table).has(key)) {
      return o.config_path + ": " + table + "." + key + " (not set: the default)";
    }
    return root.table(table).origin(key);
  }
};

void check_config(RunCheck& c) {
  TableReader root = c.doc.root();
  c.p.estimator_settings = replay::read_estimator_settings(root);
  c.p.config = read_daemon_config(root);  // every other section; unknown keys are errors
}

void check_camera(RunCheck& c) {
  const CameraConfig& cam = c.p.config.camera;
  std::string origin = "--camera";
  if (c.o.camera_path) {
    c.p.camera_path = *c.o.camera_path;
  } else if (!cam.model_path.empty()) {
    c.p.camera_path = cam.model_path;
    origin = cam.model_origin;
  } else {
    throw ConfigError(c.o.config_path +
                      ": no camera model: give [camera] model = \"cameras/NAME.toml\" or --camera "
                      "FILE");
  }
  require_readable_file(origin, c.p.camera_path);
  c.p.camera = load_camera_file(c.p.camera_path);  // parsed and plausible, or ConfigError
}

void check_target(RunCheck& c) {
  const TargetConfig& t = c.p.config.target;
  std::string origin = "--target";
  if (c.o.target_path) {
    c.p.target_path = *c.o.target_path;
  } else if (!t.model_path.empty()) {
    c.p.target_path = t.model_path;
    origin = t.model_origin;
  } else {
    throw ConfigError(c.o.config_path +
                      ": no landing target: give [target] model = \"targets/NAME.toml\" or "
                      "--target FILE");
  }
  require_readable_file(origin, c.p.target_path);
  c.p.target = load_target_file(c.p.target_path);
}

void check_estimator(RunCheck& c) {
  try {
    c.p.estimator = replay::make_estimator(c.p.camera, c.p.target, c.p.estimator_settings);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(c.p.target_path + ": " + e.what());
  }
}

void check_imu(RunCheck& c) {
  if (c.dry) {
    return;  // the dump's .imu.csv or the simulated hover (check_dump builds it)
  }
  if (c.p.config.imu.protocol == imu::ImuProtocol::kNone) {
    throw ConfigError(c.origin("imu", "protocol") +
                      ": \"none\": the daemon needs an IMU: set \"gx1\" or \"mip\", or \"mavlink\" "
                      "with [autopilot] enabled (or fly a dump without hardware: --dry-run DUMP)");
  }
}

void check_dump(RunCheck& c) {
  if (!c.dry) {
    return;
  }
  pipeline::DumpInfo info;
  info.path = *c.o.dry_run_dump;
  info.width = c.p.camera.model.width();
  info.height = c.p.camera.model.height();
  info.format = c.p.camera.model.pixel_format();
  try {
    c.p.dump_frames = std::make_unique<pipeline::DumpFrameSource>(info);
  } catch (const std::runtime_error& e) {
    throw ConfigError(std::string(e.what()) + " (camera " + c.p.camera_path + ": " +
                      std::to_string(info.width) + "x" + std::to_string(info.height) + " " +
                      std::string(to_string(info.format)) + ")");
  }
  if (const auto& w = c.p.dump_frames->warning()) {
    c.p.warnings.push_back(w->text() + " (playing the " +
                           std::to_string(c.p.dump_frames->frame_count()) + " good frames)");
  }
  const std::string imu_csv = info.path + ".imu.csv";
  try {
    if (!c.o.simulate_imu && run_file_exists(imu_csv)) {
      c.p.dump_imu = std::make_unique<pipeline::ReplayImuSource>(c.p.dump_frames->clock(), imu_csv);
      if (const auto& w = c.p.dump_imu->warning()) {
        c.p.warnings.push_back(w->text() + " (the samples before it are used)");
      }
    } else {
      c.p.dump_imu = std::make_unique<pipeline::ReplayImuSource>(c.p.dump_frames->clock(),
                                                                 c.p.config.ekf.imu_rate_hz);
    }
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
}

void check_ppm(RunCheck& c) {
  PpmConfig& ppm = c.p.config.ppm;  // the mapping was cross-checked when the config was read
  if (c.dry) {
    ppm.emitter = PpmEmitterKind::kFile;
    ppm.device = c.o.ppm_out ? *c.o.ppm_out : *c.o.dry_run_dump + ".ppm.csv";
    if (const std::string why = output_file_problem(ppm.device); !why.empty()) {
      throw ConfigError((c.o.ppm_out ? "--ppm-out " : "the dry run's PPM file ") + ppm.device +
                        ": " + why);
    }
    return;
  }
  if (ppm.device.empty()) {
    throw ConfigError(c.origin("ppm", "device") + ": the " + to_string(ppm.emitter) +
                      " emitter needs a device");
  }
  if (ppm.emitter == PpmEmitterKind::kFile) {
    if (const std::string why = output_file_problem(ppm.device); !why.empty()) {
      throw ConfigError(c.origin("ppm", "device") + ": " + ppm.device + ": " + why);
    }
  }
}

void check_depth(RunCheck& c) {
  const DepthConfig& d = c.p.config.depth;
  if (!d.enabled) {
    return;
  }
  require_readable_file(d.capture.model_origin, d.capture.model_path);
  c.p.depth_camera = load_depth_camera_file(d.capture.model_path);
  if (!c.dry) {
    return;
  }
  pipeline::DumpInfo info;
  info.path = *c.o.dry_run_dump + ".depth";
  if (!run_file_exists(info.path)) {
    throw ConfigError(c.origin("depth", "enabled") +
                      ": [depth] is enabled but the dry run has no " + info.path);
  }
  info.width = c.p.depth_camera->model.width();
  info.height = c.p.depth_camera->model.height();
  info.format = c.p.depth_camera->pixel_format();
  info.fps = d.capture.fps > 0 ? d.capture.fps : 30.0;
  try {
    c.p.dump_depth = std::make_unique<pipeline::DumpFrameSource>(info, 6, c.p.dump_frames->clock());
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  if (const auto& w = c.p.dump_depth->warning()) {
    c.p.warnings.push_back(w->text() + " (playing the " +
                           std::to_string(c.p.dump_depth->frame_count()) + " good frames)");
  }
}

void check_outputs(RunCheck& c) {
  if (c.o.record_dir) {
    if (const std::string why = output_dir_problem(*c.o.record_dir); !why.empty()) {
      throw ConfigError("--record " + *c.o.record_dir + ": " + why);
    }
  }
  if (c.o.log_file) {
    if (const std::string why = output_file_problem(*c.o.log_file); !why.empty()) {
      throw ConfigError("--log-file " + *c.o.log_file + ": " + why);
    }
  }
}

// Effective capability bit from /proc/self/status (CAP_SYS_NICE 23, CAP_IPC_LOCK 14).
bool has_capability(int bit) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("CapEff:", 0) == 0) {
      const unsigned long long caps = std::stoull(line.substr(7), nullptr, 16);
      return ((caps >> bit) & 1ULL) != 0;
    }
  }
  return false;
}

void check_threads(RunCheck& c) {
  const DaemonConfig& cfg = c.p.config;
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  const bool know_cpus = ::sched_getaffinity(0, sizeof allowed, &allowed) == 0;
  int max_priority = 0;
  for (ThreadRole r : kAllThreadRoles) {
    const ThreadSpec& s = cfg.thread(r);
    max_priority = std::max(max_priority, s.priority);
    if (know_cpus && s.cpu >= 0 && (s.cpu >= CPU_SETSIZE || !CPU_ISSET(s.cpu, &allowed))) {
      c.p.warnings.push_back(
          c.origin("threads", thread_role_name(r)) + ".cpu = " + std::to_string(s.cpu) +
          ": this machine has no CPU " + std::to_string(s.cpu) + " for this process (" +
          std::to_string(CPU_COUNT(&allowed)) + " CPUs): the thread would run unpinned");
    }
  }
  if (cfg.realtime.bench_mode) {
    return;  // arming without SCHED_FIFO or locked memory is allowed
  }
  rlimit rt{};
  if (max_priority > 0 && !has_capability(23) && ::getrlimit(RLIMIT_RTPRIO, &rt) == 0 &&
      rt.rlim_cur != RLIM_INFINITY && rt.rlim_cur < static_cast<rlim_t>(max_priority)) {
    c.p.warnings.push_back(
        "SCHED_FIFO priority " + std::to_string(max_priority) +
        " is not permitted for this user here (RLIMIT_RTPRIO " + std::to_string(rt.rlim_cur) +
        ", no CAP_SYS_NICE): the threads would run with normal scheduling and the flight modes "
        "refuse to arm ([realtime] bench_mode = false); the systemd unit grants both");
  }
  rlimit mem{};
  if (cfg.realtime.lock_memory && !has_capability(14) && ::getrlimit(RLIMIT_MEMLOCK, &mem) == 0 &&
      mem.rlim_cur != RLIM_INFINITY) {
    c.p.warnings.push_back(
        "[realtime] lock_memory: mlockall is limited here (RLIMIT_MEMLOCK " +
        std::to_string(mem.rlim_cur / 1024) +
        " KiB, no CAP_IPC_LOCK): memory would not be locked and the flight modes refuse to arm; "
        "the systemd unit grants it");
  }
}

}  // namespace

RunPlan prepare_run(const RunOptions& o) {
  RunPlan plan;
  RunCheck c{o, plan, TomlDocument::load(o.config_path), o.dry_run_dump.has_value()};
  // The checks, in order (run_checks.h says what each covers). Each throws ConfigError naming
  // FILE:LINE:COL: key or the option; warnings go to plan.warnings.
  check_config(c);
  check_camera(c);
  check_target(c);
  check_estimator(c);
  check_imu(c);
  check_dump(c);
  check_ppm(c);
  check_depth(c);
  check_outputs(c);
  if (c.dry) {
    // Nothing flies in a dry run: allow arming without SCHED_FIFO and no mlockall (sanitizer
    // shadow memory is huge).
    plan.config.realtime.bench_mode = true;
    plan.config.realtime.lock_memory = false;
  }
  check_threads(c);
  return plan;
}

std::string describe_run_plan(const RunPlan& p, const RunOptions& o) {
  const DaemonConfig& c = p.config;
  std::string t;
  char line[512];
  const auto add = [&t](const std::string& s) { t += s + "\n"; };
  add("config " + o.config_path + ": ok");
  add(std::string("  mode       ") +
      (o.dry_run_dump ? "dry run of " + *o.dry_run_dump + " (no hardware opened)"
                      : "flight (devices are opened by `deckhand run`, not by this check)"));
  const Intrinsics& k = p.camera.model.intrinsics();
  std::snprintf(
      line, sizeof line,
      "  camera     %s: %s %dx%d %s, fx %s fy %s cx %s cy %s px, field of view %.1f x "
      "%.1f deg",
      p.camera_path.c_str(), p.camera.model.name().c_str(), p.camera.model.width(),
      p.camera.model.height(), std::string(to_string(p.camera.model.pixel_format())).c_str(),
      shortest_text(k.fx).c_str(), shortest_text(k.fy).c_str(), shortest_text(k.cx).c_str(),
      shortest_text(k.cy).c_str(), field_of_view_deg(k.fx, k.cx, p.camera.model.width()),
      field_of_view_deg(k.fy, k.cy, p.camera.model.height()));
  add(line);
  if (!o.dry_run_dump) {
    add("  capture    " + c.camera.device + " at " + shortest_text(c.camera.fps) + " fps, " +
        std::to_string(c.camera.buffers) + " buffers");
  }
  const std::string kind =
      std::holds_alternative<MoireTarget>(p.target.target) ? "moire" : "H marker";
  add("  target     " + p.target_path + " (" + kind + "), estimator " +
      std::string(p.estimator->name()));
  if (o.dry_run_dump) {
    add("  frames     " + std::to_string(p.dump_frames->frame_count()) + " from " +
        *o.dry_run_dump);
    add(std::string("  imu        ") + p.dump_imu->name() +
        (p.dump_imu->simulated() ? " at " + shortest_text(c.ekf.imu_rate_hz) + " Hz" : ""));
  } else if (c.autopilot.enabled) {
    add("  imu        the autopilot's, over " + c.autopilot.link.text + " at " +
        shortest_text(c.autopilot.imu_rate_hz) + " Hz");
  } else {
    add(std::string("  imu        ") + imu::to_string(c.imu.protocol) + " on " + c.imu.device +
        " at " + std::to_string(c.imu.baud) + " baud");
  }
  if (c.autopilot.enabled && !o.dry_run_dump) {
    add("  autopilot  " + c.autopilot.link.text + ", LANDING_TARGET " +
        to_string(c.autopilot.landing_target) + " (companion mode: no PPM)");
  } else {
    add(std::string("  ppm        ") + to_string(c.ppm.emitter) + " on " + c.ppm.device + ", " +
        std::to_string(c.ppm.channel_count) + " channels " + c.ppm.channel_order + ", frame " +
        shortest_text(c.ppm.frame_period_us) + " us, failsafe " + to_string(c.ppm.failsafe_mode) +
        " after " + std::to_string(c.ppm.failsafe_timeout_ms) + " ms");
  }
  add(std::string("  flight     hover ") + shortest_text(c.flight.hover_height_m) +
      " m, failsafe " + to_string(c.flight.failsafe) +
      (o.auto_engage || o.dry_run_dump ? ", arms and engages at start" : ""));
  add(std::string("  depth      ") +
      (c.depth.enabled ? c.depth.capture.device + " (" + c.depth.capture.model_path + ")" : "off"));
  add(std::string("  can        ") +
      (c.can.enabled ? c.can.iface + " node " + std::to_string(c.can.node_id) : "off"));
  add(std::string("  pilot      ") + (c.pilot.enabled ? c.pilot.device : "off (no receiver)"));
  add(std::string("  telemetry  ") +
      (c.telemetry.enabled ? c.telemetry.udp_host + ":" + std::to_string(c.telemetry.udp_port)
                           : "off"));
  add(std::string("  realtime   lock_memory=") + (c.realtime.lock_memory ? "yes" : "no") +
      " bench_mode=" + (c.realtime.bench_mode ? "yes" : "no"));
  std::snprintf(line, sizeof line, "  %-10s %8s %5s %10s", "thread", "priority", "cpu",
                "stack_kib");
  add(line);
  for (ThreadRole r : kAllThreadRoles) {
    const ThreadSpec& s = c.thread(r);
    std::snprintf(line, sizeof line, "  %-10s %8d %5d %10zu", thread_role_name(r), s.priority,
                  s.cpu, s.stack_bytes / 1024);
    add(line);
  }
  for (const std::string& w : p.warnings) {
    add("  warning: " + w);
  }
  return t;
}

}  // namespace deckhand::wiring
