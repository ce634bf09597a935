// deckhand sitl --autopilot tcp:HOST:PORT --camera CAM --target TGT --target-at N,E
//     --takeoff-m H --approach-offset-m R [--speedup S] [--fps F] [faults ...]
// Companion mode with an ArduCopter SITL in the loop (docs/autopilot.md).

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/atomic_file.h"
#include "cli/command_registry.h"
#include "cli/option_checks.h"
#include "config/toml_reader.h"
#include "wiring/sitl_run.h"

namespace deckhand::cli {
namespace {

struct CliSitlOptions {
  wiring::SitlOptions run;
  std::string target_at;
  std::string config;
  std::string landing_target;
  std::string diag_out;
};

// "N,E" in metres; false when it is not two finite numbers.
bool parse_north_east(const std::string& v, double& n, double& e) {
  const auto comma = v.find(',');
  if (comma == std::string::npos) {
    return false;
  }
  try {
    std::size_t used_n = 0, used_e = 0;
    const std::string a = v.substr(0, comma), b = v.substr(comma + 1);
    n = std::stod(a, &used_n);
    e = std::stod(b, &used_e);
    return used_n == a.size() && used_e == b.size() && std::isfinite(n) && std::isfinite(e);
  } catch (const std::exception&) {
    return false;
  }
}

int sitl_command(CliSitlOptions& o) {
  if (!parse_north_east(o.target_at, o.run.target_n_m, o.run.target_e_m)) {
    std::fprintf(stderr, "deckhand sitl: --target-at \"%s\": expected N,E in metres (e.g. 4,-4)\n",
                 o.target_at.c_str());
    return kExitBadInput;
  }
  if (!o.config.empty()) {
    o.run.config_path = o.config;
  }
  if (!o.landing_target.empty()) {
    o.run.landing_target = o.landing_target == "px4" ? LandingTargetForm::kPx4
                           : o.landing_target == "ardupilot-position"
                               ? LandingTargetForm::kArduPilotPosition
                               : LandingTargetForm::kArduPilot;
  }
  if (!o.diag_out.empty()) {
    check_output_file("--diag-out", o.diag_out);  // before the flight, not after it
  }
  try {
    wiring::SitlResult result;
    const int rc = wiring::run_sitl(o.run, &result);
    if (!o.diag_out.empty()) {
      write_file_atomically(o.diag_out, result.diag_csv);
      std::printf("wrote %s\n", o.diag_out.c_str());
    }
    return rc == 0 ? kExitOk : kExitFailure;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "deckhand sitl: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "deckhand sitl: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "deckhand sitl: %s\n", e.what());
    return kExitFailure;
  }
}

const CommandRegistration sitl_registration{
    160, "sitl",
    [](CLI::App& app) -> CommandMain {
      auto o = std::make_shared<CliSitlOptions>();
      auto* sub = app.add_subcommand(
          "sitl",
          "Land an ArduCopter SITL on deckhand's LANDING_TARGET: the camera rendered from the "
          "SITL's truth, the daemon's vision and companion path in the loop");
      sub->add_option("--autopilot", o->run.autopilot,
                      "MAVLink link to the SITL: tcp:HOST:PORT (SITL's 5760), udp:ADDR:PORT, "
                      "udpout:HOST:PORT or serial:DEVICE[:BAUD]")
          ->required();
      sub->add_option("--camera", o->run.camera_path, "Camera file")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--target", o->run.target_path, "Target file of the landing target")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--target-at", o->target_at,
                      "Where the target stands on the ground: N,E metres from home")
          ->required();
      sub->add_option("--target-yaw-deg", o->run.target_yaw_deg,
                      "Heading of the target's x axis [deg] (default 0: north)")
          ->check(number_range(-360.0, 360.0));
      sub->add_option("--takeoff-m", o->run.takeoff_m, "Take-off height at home [m] (0.5 to 100)")
          ->required()
          ->check(number_range(0.5, 100.0));
      sub->add_option("--approach-offset-m", o->run.approach_offset_m,
                      "Fly to the point this far short of the target before LAND [m] (0 to 100)")
          ->required()
          ->check(number_range(0.0, 100.0));
      sub->add_option("--speedup", o->run.speedup,
                      "Set the SITL's SIM_SPEEDUP to S for the flight (0.1 to 20; default: leave "
                      "it as started)")
          ->check(number_range(0.1, 20.0));
      sub->add_option("--fps", o->run.fps,
                      "Camera frames per second of simulated time (1 to 60; default 10)")
          ->capture_default_str()
          ->check(number_range(1.0, 60.0));
      sub->add_option(
             "-c,--config", o->config,
             "Daemon config: estimator sections and [autopilot] (ids, LANDING_TARGET form)")
          ->check(CLI::ExistingFile);
      sub->add_option("--landing-target", o->landing_target,
                      "LANDING_TARGET form: ardupilot (BODY_FRD angles, default), "
                      "ardupilot-position (BODY_FRD x/y/z) or px4 (LOCAL_NED)")
          ->check(CLI::IsMember({"ardupilot", "ardupilot-position", "px4"}));
      sub->add_option("--duration", o->run.duration_s,
                      "Give up after this many seconds of wall clock (1 to 3600; default 170)")
          ->check(number_range(1.0, 3600.0));
      sub->add_option("--seed", o->run.seed, "Seed of the camera noise")->capture_default_str();
      sub->add_flag("--truth-sensor", o->run.truth_sensor,
                    "Diagnostic: LANDING_TARGET from the SITL's truth (a perfect sensor) instead "
                    "of the camera");
      sub->add_option("--diag-out", o->diag_out,
                      "Diagnostics: one CSV row per pose, the vision's target vector and "
                      "LANDING_TARGET angles beside the truth's at the same capture time");
      sub->add_option("--plnd-lag-s", o->run.plnd_lag_s,
                      "The autopilot's PLND_LAG, for the target position it infers (diagnostic "
                      "line; 0 to 1, default 0.05)")
          ->check(number_range(0.0, 1.0));
      sub->add_option("--cover-below-m", o->run.cover_below_m,
                      "Fault: cover the target (black frames) once the descent passes this height")
          ->check(positive_number());
      sub->add_option("--cover-s", o->run.cover_s, "... for this long [s of simulated time]")
          ->capture_default_str()
          ->check(number_range(0.1, 30.0));
      sub->add_option("--late-below-m", o->run.late_below_m,
                      "Fault: 5 frames stamped 0.8 s late once the descent passes this height")
          ->check(positive_number());
      sub->add_option("--drop-link-below-m", o->run.drop_link_below_m,
                      "Fault: drop the MAVLink link once the descent passes this height")
          ->check(positive_number());
      sub->add_option("--drop-link-s", o->run.drop_link_s, "... for this long [s of wall clock]")
          ->capture_default_str()
          ->check(number_range(0.1, 30.0));
      return [o] { return sitl_command(*o); };
    },
    "deckhand sitl --autopilot tcp:127.0.0.1:5760 --camera config/cameras/cam-moire.toml "
    "--target config/targets/mt1.toml --target-at 1.0,-0.5"};

}  // namespace
}  // namespace deckhand::cli
