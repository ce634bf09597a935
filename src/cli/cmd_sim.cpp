// deckhand sim --scenario FILE [--out FILE] [--duration S] [--metrics-from S] [--plot DIR]
// deckhand sim --scenario FILE --runs N [--jobs J] [--seed S] [--summary-json OUT]
//              [--csv-dir DIR] [--plot DIR]       (a campaign: cmd_sim_campaign.cpp)
// deckhand sim --scenario FILE --run K [--seed S] [--out FILE] [--plot DIR]
//              (run K of that campaign alone: its draws, its flight, its CSV and plots)
//
// The closed loop (issue 9, docs/simulation.md): the daemon's flight core flies the simulated
// quadrotor through the simulated trainer path, seeing the renderer's frames through the real
// vision estimator. Deterministic: the same scenario gives the same bytes.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli/atomic_file.h"
#include "cli/command_registry.h"
#include "cli/option_checks.h"
#include "cli/renamed_options.h"
#include "cli/sim_campaign.h"
#include "core/number_text.h"
#include "replay/plot.h"
#include "sim/campaign.h"
#include "sim/scenario_file.h"
#include "sim/sim_metrics.h"

namespace deckhand::cli {
namespace {

struct SimOptions {
  std::string scenario, csv, plot_dir;
  double duration_s = 0.0;       // 0: the scenario's
  double metrics_from_s = -1.0;  // < 0: the scenario's
  // A campaign (--runs): cmd_sim_campaign.cpp.
  int runs = 0;
  int jobs = 1;
  std::optional<int> run;  // --run K: one run of the campaign
  std::optional<std::uint64_t> seed;
  std::string summary_json, csv_dir;
};

// The options that only mean something in a campaign, and --csv that does not.
int sim_check_campaign_options(const SimOptions& o) {
  const char* needs_runs = !o.summary_json.empty() ? "--summary-json"
                           : !o.csv_dir.empty()    ? "--csv-dir"
                           : o.jobs != 1           ? "--jobs"
                                                   : nullptr;
  if (o.runs == 0 && needs_runs != nullptr) {
    std::fprintf(stderr, "deckhand sim: %s needs --runs N (a campaign of N landings)\n",
                 needs_runs);
    return kExitBadInput;
  }
  if (o.runs > 0 && o.run) {
    std::fprintf(stderr,
                 "deckhand sim: --run K flies one run of a campaign; give it without --runs "
                 "(the same --seed flies the same run)\n");
    return kExitBadInput;
  }
  if (o.runs > 0 && !o.csv.empty()) {
    std::fprintf(stderr,
                 "deckhand sim: --out writes one flight; a campaign writes one CSV per run "
                 "with --csv-dir DIR\n");
    return kExitBadInput;
  }
  return kExitOk;
}

// What --plot needs, checked before the run: a long flight should not end in "no matplotlib".
int sim_check_plot_tools() {
  std::string why;
  if (!replay::find_plot_script(replay::kPlotSimScript, &why)) {
    std::fprintf(stderr, "deckhand sim: --plot: %s\n", why.c_str());
    return kExitBadInput;
  }
  if (const auto err = replay::check_plot_python()) {
    std::fprintf(stderr, "deckhand sim: --plot: %s\n", err->c_str());
    return kExitFailure;
  }
  return kExitOk;
}

int run_sim_command(const SimOptions& o) {
  if (const int rc = sim_check_campaign_options(o); rc != kExitOk) {
    return rc;
  }
  if (o.runs > 0) {
    return run_sim_campaign(
        {o.scenario, o.runs, o.jobs, o.seed, o.duration_s, o.summary_json, o.csv_dir, o.plot_dir});
  }
  // Everything that can be refused is, before the flight (a long one must not end in "cannot
  // create").
  if (!o.plot_dir.empty()) {
    if (const int rc = sim_check_plot_tools(); rc != kExitOk) {
      return rc;
    }
    check_output_dir("--plot", o.plot_dir);
  }
  if (!o.csv.empty()) {
    check_output_file("--out", o.csv);
  }
  sim::Scenario sc = sim::load_scenario_file(o.scenario);
  std::string window_from = sc.metrics_from_origin;
  if (o.metrics_from_s >= 0.0) {
    sc.metrics_from_s = o.metrics_from_s;
    window_from = "--metrics-from";
  }
  if (o.duration_s > 0.0) {
    sc.settings.duration_s = o.duration_s;
  }
  // Metrics over an empty window are zeros that look like a perfect flight.
  if (sc.settings.duration_s <= sc.metrics_from_s) {
    throw ConfigError(
        (o.duration_s > 0.0 ? "--duration " : sc.metrics_from_origin + ": duration_s ") +
        shortest_text(sc.settings.duration_s) +
        " s ends the flight before its metrics window opens (" + window_from + " = " +
        shortest_text(sc.metrics_from_s) + " s): give more than " +
        shortest_text(sc.metrics_from_s) + " s, or an earlier --metrics-from");
  }
  if (o.seed) {
    sc.settings.seed = *o.seed;
  }
  const std::uint64_t campaign_seed = sc.settings.seed;
  sim::DispersionDraw draw;
  if (o.run) {
    // What the campaign flies as run K (its dispersion draws, ended shortly after landing);
    // the campaign's seed is --seed, else the scenario's.
    sc.settings = sim::run_settings(sc, sc.settings.seed, *o.run, o.duration_s, &draw);
  }
  const sim::SimResult r = sim::run_sim(sc.settings);
  const sim::SimMetrics m =
      sim::compute_metrics(r, sc.metrics_from_s, sc.settings.daemon.flight.hover_height_m);
  std::printf("scenario               %s (%.1f s simulated)\n", sc.name.c_str(),
              sc.settings.duration_s);
  if (o.run) {
    std::printf("campaign run           %d of seed %llu (run seed %llu)\n", *o.run,
                static_cast<unsigned long long>(campaign_seed),
                static_cast<unsigned long long>(sim::run_seed(campaign_seed, *o.run)));
    // What the run drew (runs.csv's draw columns), to see why it went as it did.
    const sim::DispersionDraw& d = draw;
    std::printf(
        "drawn_release          at (%.3f, %.3f, %.3f) m moving (%.3f, %.3f, %.3f) m/s, "
        "yaw %.1f deg\n",
        d.position_m.x(), d.position_m.y(), d.position_m.z(), d.velocity_m_s.x(),
        d.velocity_m_s.y(), d.velocity_m_s.z(), d.yaw_deg);
    std::printf("drawn_air              wind %.2f m/s from %.0f deg, gust sigma_u %.2f m/s\n",
                d.wind_speed_m_s, d.wind_direction_deg, d.gust_sigma_u_m_s);
    std::printf(
        "drawn_imu              gyro bias (%.3f, %.3f, %.3f) deg/s, accel bias (%.3f, "
        "%.3f, %.3f) m/s2\n",
        d.gyro_bias_deg_s.x(), d.gyro_bias_deg_s.y(), d.gyro_bias_deg_s.z(), d.accel_bias_m_s2.x(),
        d.accel_bias_m_s2.y(), d.accel_bias_m_s2.z());
    std::printf("drawn_camera           latency %.4f s, exposure %.4f s, lighting x%.3f\n",
                d.latency_s, d.exposure_s, d.lighting_gain);
    std::printf(
        "drawn_vehicle          mass %.3f kg, max thrust %.2f N; deck heave %.3f m, roll "
        "%.2f deg, pitch %.2f deg\n",
        d.mass_kg, d.max_thrust_n, d.deck_heave_amplitude_m, d.deck_roll_amplitude_deg,
        d.deck_pitch_amplitude_deg);
  }
  std::fputs(sim::format_metrics(m, r, &sc.goals).c_str(), stdout);
  // The script reads the CSV, so --plot alone still writes one, beside the plots.
  std::string csv = o.csv;
  if (csv.empty() && !o.plot_dir.empty()) {
    std::filesystem::create_directories(o.plot_dir);
    csv = (std::filesystem::path(o.plot_dir) / "sim.csv").string();
  }
  if (!csv.empty()) {
    write_file_atomically(csv, sim::records_csv(r));
    std::printf("csv                    %s\n", csv.c_str());
  }
  if (!o.plot_dir.empty()) {
    std::fflush(stdout);
    if (const auto err = replay::run_plot_script(replay::kPlotSimScript, {csv, o.plot_dir})) {
      std::fprintf(stderr, "deckhand sim: --plot: %s\n", err->c_str());
      return kExitFailure;
    }
    std::printf("plots                  %s (position.png, attitude.png, commands.png, modes.png)\n",
                o.plot_dir.c_str());
  }
  return kExitOk;
}

const CommandRegistration sim_registration{
    320, "sim",
    [](CLI::App& app) -> CommandMain {
      auto o = std::make_shared<SimOptions>();
      auto* sub = app.add_subcommand(
          "sim",
          "Fly a scenario in closed loop: the daemon's estimator, flight modes and controller "
          "on a simulated quadrotor, camera (rendered) and IMU; prints the flight's metrics");
      sub->add_option("--scenario", o->scenario, "Scenario file (config/scenarios/*.toml)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_option("-o,--out", o->csv,
                      "Write one CSV row per flight-core cycle (truth, estimate, mode, sticks, "
                      "deck)");
      rename_option(*sub, "--csv", "--out");
      sub->add_option("--duration", o->duration_s,
                      "Simulated seconds (default: the scenario's duration_s)")
          ->check(positive_number());
      sub->add_option("--metrics-from", o->metrics_from_s,
                      "Hover metrics from this time on [s] (default: the scenario's "
                      "metrics_from_s); before --duration")
          ->check(non_negative_number());
      sub->add_option("--plot", o->plot_dir,
                      "Write position, attitude, commands and modes PNG plots to DIR "
                      "(python3-matplotlib; the CSV goes to DIR/sim.csv unless --out is given); "
                      "with --runs: the touchdown points over the target and the offset's CDF");
      sub->add_option("--runs", o->runs,
                      "Fly a campaign of N landings, each with the scenario's [dispersion] "
                      "drawn from the seed and the run's index")
          ->check(count_range(1, 100000));
      sub->add_option("--run", o->run,
                      "Fly run K of the campaign alone (the run index of runs.csv; same --seed): "
                      "its dispersion draws, with --out and --plot")
          ->check(count_range(0, 99999));
      sub->add_option("--jobs", o->jobs, "Campaign: fly J runs at a time (threads; default 1)")
          ->check(count_range(1, 256));
      sub->add_option("--seed", o->seed,
                      "Seed (default: the scenario's): a campaign's runs derive theirs from it, "
                      "the same for any --jobs");
      sub->add_option("--summary-json", o->summary_json,
                      "Campaign: write the summary (counts, touchdown p50/p95/max, goals, "
                      "sim_speed_x) as JSON to OUT");
      sub->add_option("--csv-dir", o->csv_dir,
                      "Campaign: write DIR/runs.csv (one row per run: draws and touchdown) and "
                      "DIR/run-NNNN.csv (each run's cycles)");
      return [o] { return run_sim_command(*o); };
    },
    "deckhand sim --scenario config/scenarios/hover-moire.toml --out hover.csv"};

}  // namespace
}  // namespace deckhand::cli
