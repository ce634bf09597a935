#pragma once
// `deckhand sitl` without the command line (docs/autopilot.md): the daemon's companion path
// with an ArduCopter SITL in the loop. Connects to the SITL, flies the mission (companion/
// mission.h), renders the camera from the SITL's truth (companion/truth_camera.h), runs the
// frames through the daemon's own Pipeline in companion mode (vision → LANDING_TARGET, the
// autopilot's IMU in) and reports the touchdown against the target's centre.
//
// Thread model: run_sitl() runs on the main thread (the mission and the report); the pipeline's
// threads do the rest.
#include <cstdint>
#include <optional>
#include <string>

#include "telemetry/telemetry_config.h"

namespace deckhand::wiring {

struct SitlOptions {
  std::string autopilot = "tcp:127.0.0.1:5760";
  std::string camera_path;
  std::string target_path;
  std::optional<std::string> config_path;  // the daemon config (estimator sections, [autopilot])
  double target_n_m = 0.0;
  double target_e_m = 0.0;
  double target_yaw_deg = 0.0;  // heading of the target's x axis
  double takeoff_m = 1.5;
  double approach_offset_m = 0.3;
  double speedup = 0.0;       // > 0: SIM_SPEEDUP for the flight
  double fps = 10.0;          // camera frames per second of simulated time
  double duration_s = 170.0;  // give up after this long (wall clock)
  std::uint64_t seed = 1;
  std::optional<LandingTargetForm> landing_target;  // default: [autopilot] landing_target
  // Diagnostic: LANDING_TARGET from the SITL's truth (a perfect sensor, no camera), to tell the
  // autopilot's share of a miss from the vision's.
  bool truth_sensor = false;
  // Faults (docs/faults.md), each once in the descent below the height given (< 0: off).
  double cover_below_m = -1.0;
  double cover_s = 2.0;
  double late_below_m = -1.0;
  double drop_link_below_m = -1.0;
  double drop_link_s = 1.5;
  // Diagnostics: the autopilot's PLND_LAG, for the target position it infers from each
  // LANDING_TARGET (the vision-against-truth line; docs/autopilot.md).
  double plnd_lag_s = 0.05;
};

// What a run leaves for the caller beyond its exit status.
struct SitlResult {
  std::string diag_csv;  // per-pose diagnostics (companion/sighting_log.h), when asked for
};

// Exit status: 0 landed and disarmed, 1 the link or the flight failed (reason printed).
// Throws ConfigError / std::runtime_error for bad input (the caller maps it to exit 2).
// `result` may be null; with it, result->diag_csv is filled.
int run_sitl(const SitlOptions& options, SitlResult* result = nullptr);

}  // namespace deckhand::wiring
