// deckhand sim --scenario FILE --runs N [--jobs J] [--seed S] [--summary-json OUT]
//              [--csv-dir DIR] [--plot DIR]
//
// The campaign mode of `deckhand sim` (cmd_sim.cpp parses the options): N landings of the
// scenario with its [dispersion] drawn per run, on J threads; sim/campaign.h flies them.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "cli/atomic_file.h"
#include "cli/command_registry.h"
#include "cli/sim_campaign.h"
#include "replay/plot.h"
#include "sim/campaign.h"
#include "sim/campaign_report.h"
#include "sim/scenario_file.h"
#include "sim/sim_metrics.h"

namespace deckhand::cli {
namespace {

constexpr replay::PlotScript kPlotCampaignScript{"plot-campaign.py",
                                                 "DECKHAND_PLOT_CAMPAIGN_SCRIPT"};

// An output directory that exists (created if need be) and can be written, or one line why not.
std::optional<std::string> campaign_out_dir(const char* option, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return std::string(option) + ": " + dir + ": cannot create the directory" +
           (ec ? ": " + ec.message() : std::string());
  }
  if (access(dir.c_str(), W_OK) != 0) {
    return std::string(option) + ": " + dir + ": the directory is not writable";
  }
  return std::nullopt;
}

// A file path whose directory exists and can be written.
std::optional<std::string> campaign_out_file(const char* option, const std::string& path) {
  const std::filesystem::path p(path);
  const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : ".";
  if (!std::filesystem::is_directory(dir)) {
    return std::string(option) + ": " + path + ": no directory " + dir.string();
  }
  if (access(dir.c_str(), W_OK) != 0) {
    return std::string(option) + ": " + path + ": the directory " + dir.string() +
           " is not writable";
  }
  if (std::filesystem::is_directory(p)) {
    return std::string(option) + ": " + path + ": is a directory";
  }
  return std::nullopt;
}

double load_average_1min() {
  double load[1] = {-1.0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

std::string run_csv_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "run-%04d.csv", index);
  return name;
}

}  // namespace

int run_sim_campaign(const SimCampaignOptions& o) {
  // Everything that could stop the campaign's output is checked before its first run.
  for (const auto& [option, path] :
       {std::pair<const char*, const std::string&>{"--summary-json", o.summary_json}}) {
    if (!path.empty()) {
      if (const auto err = campaign_out_file(option, path)) {
        std::fprintf(stderr, "deckhand sim: %s\n", err->c_str());
        return kExitBadInput;
      }
    }
  }
  for (const auto& [option, dir] :
       {std::pair<const char*, const std::string&>{"--csv-dir", o.csv_dir},
        std::pair<const char*, const std::string&>{"--plot", o.plot_dir}}) {
    if (!dir.empty()) {
      if (const auto err = campaign_out_dir(option, dir)) {
        std::fprintf(stderr, "deckhand sim: %s\n", err->c_str());
        return kExitBadInput;
      }
    }
  }
  if (!o.plot_dir.empty()) {
    std::string why;
    if (!replay::find_plot_script(kPlotCampaignScript, &why)) {
      std::fprintf(stderr, "deckhand sim: --plot: %s\n", why.c_str());
      return kExitBadInput;
    }
    if (const auto err = replay::check_plot_python()) {
      std::fprintf(stderr, "deckhand sim: --plot: %s\n", err->c_str());
      return kExitFailure;
    }
  }
  const sim::Scenario sc = sim::load_scenario_file(o.scenario);
  sim::CampaignOptions co;
  co.runs = o.runs;
  co.jobs = o.jobs;
  co.seed = o.seed.value_or(sc.settings.seed);
  co.duration_s = o.duration_s;
  const bool terminal = isatty(fileno(stderr)) != 0;
  std::string runs_csv = sim::runs_csv_header();
  std::vector<std::string> rows(static_cast<std::size_t>(o.runs));
  int landed = 0, crashes = 0;
  double simulated = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  co.on_run = [&](const sim::RunOutcome& r, const sim::SimResult& result, int done) {
    rows[static_cast<std::size_t>(r.index)] = sim::runs_csv_row(r);
    if (!o.csv_dir.empty()) {
      write_file_atomically((std::filesystem::path(o.csv_dir) / run_csv_name(r.index)).string(),
                            sim::records_csv(result));
    }
    landed += r.landed ? 1 : 0;
    crashes += r.crashed ? 1 : 0;
    simulated += r.simulated_s;
    if (terminal) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = wall > 0.0 ? simulated / (wall * co.jobs) : 0.0;
      const double eta = done > 0 ? wall * (o.runs - done) / done : 0.0;
      std::fprintf(stderr,
                   "\r%s: %d/%d runs, %d landed, %d crashes, %.1fx real time per job, "
                   "%.0f s to go   ",
                   sc.name.c_str(), done, o.runs, landed, crashes, rate, eta);
      std::fflush(stderr);
    }
  };
  const sim::CampaignResult res = sim::run_campaign(sc, co);
  if (terminal) {
    std::fputc('\n', stderr);
  }
  for (const std::string& row : rows) {
    runs_csv += row;
  }
  sim::CampaignInfo info;
  info.scenario = sc.name;
  info.target = std::visit([](const auto& t) { return t.name; }, sc.settings.target.target);
  info.seed = co.seed;
  info.goals = &sc.goals;
  info.load_1min = load_average_1min();
  std::fputs(sim::campaign_text(info, res.summary).c_str(), stdout);
  if (!o.summary_json.empty()) {
    write_file_atomically(o.summary_json, sim::campaign_json(info, res.summary));
    std::printf("summary_json           %s\n", o.summary_json.c_str());
  }
  if (!o.csv_dir.empty()) {
    write_file_atomically((std::filesystem::path(o.csv_dir) / "runs.csv").string(), runs_csv);
    std::printf("csv_dir                %s (runs.csv, run-NNNN.csv)\n", o.csv_dir.c_str());
  }
  if (!o.plot_dir.empty()) {
    const std::string runs = (std::filesystem::path(o.plot_dir) / "runs.csv").string();
    const std::string outline = (std::filesystem::path(o.plot_dir) / "outline.csv").string();
    write_file_atomically(runs, runs_csv);
    write_file_atomically(outline, sim::target_outline_csv(sc.settings.target));
    std::fflush(stdout);
    if (const auto err =
            replay::run_plot_script(kPlotCampaignScript, {runs, outline, o.plot_dir, sc.name})) {
      std::fprintf(stderr, "deckhand sim: --plot: %s\n", err->c_str());
      return kExitFailure;
    }
    std::printf("plots                  %s (touchdowns.png, offset-cdf.png)\n", o.plot_dir.c_str());
  }
  return kExitOk;
}

}  // namespace deckhand::cli
