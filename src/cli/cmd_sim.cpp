// deckhand sim --scenario FILE [--csv FILE] [--duration S]
//
// The closed loop (issue 9, docs/simulation.md): the daemon's flight core flies the simulated
// quadrotor through the simulated trainer path, seeing the renderer's frames through the real
// vision estimator. Deterministic: the same scenario gives the same bytes.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli/command_registry.h"
#include "sim/scenario_file.h"
#include "sim/sim_metrics.h"

namespace deckhand::cli {
namespace {

struct SimOptions {
  std::string scenario, csv;
  double duration_s = 0.0;  // 0: the scenario's
};

void write_sim_csv(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  }
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  }
}

int run_sim_command(const SimOptions& o) {
  sim::Scenario sc = sim::load_scenario_file(o.scenario);
  if (o.duration_s > 0.0) {
    sc.settings.duration_s = o.duration_s;
  }
  const sim::SimResult r = sim::run_sim(sc.settings);
  const sim::SimMetrics m =
      sim::compute_metrics(r, sc.metrics_from_s, sc.settings.daemon.flight.hover_height_m);
  std::printf("scenario               %s (%.1f s simulated)\n", sc.name.c_str(),
              sc.settings.duration_s);
  std::fputs(sim::format_metrics(m, r).c_str(), stdout);
  if (!o.csv.empty()) {
    write_sim_csv(o.csv, sim::records_csv(r));
    std::printf("csv                    %s\n", o.csv.c_str());
  }
  return kExitOk;
}

const CommandRegistration sim_registration{
    320, "sim", [](CLI::App& app) -> CommandMain {
      auto o = std::make_shared<SimOptions>();
      auto* sub = app.add_subcommand(
          "sim",
          "Fly a scenario in closed loop: the daemon's estimator, flight modes and controller "
          "on a simulated quadrotor, camera (rendered) and IMU; prints the flight's metrics");
      sub->add_option("--scenario", o->scenario, "Scenario file (config/scenarios/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("--csv", o->csv,
                      "Write one row per flight-core cycle (truth, estimate, mode, sticks, deck)");
      sub->add_option("--duration", o->duration_s,
                      "Simulated seconds (default: the scenario's duration_s)");
      return [o] { return run_sim_command(*o); };
    }};

}  // namespace
}  // namespace deckhand::cli
