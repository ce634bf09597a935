#pragma once
// `deckhand sim --runs N` (issue 20, docs/simulation.md "Campaigns"): the command side of a
// campaign — output paths checked before the work, the progress line on a terminal, the summary
// printed with its goals, and the summary JSON, per-run CSVs and plots written. The campaign
// itself is sim/campaign.h. Called by cmd_sim.cpp.
#include <cstdint>
#include <optional>
#include <string>

namespace deckhand::cli {

struct SimCampaignOptions {
  std::string scenario;
  int runs = 0;
  int jobs = 1;
  std::optional<std::uint64_t> seed;  // default: the scenario's
  double duration_s = 0.0;            // each run's cap (0: the scenario's)
  std::string summary_json, csv_dir, plot_dir;
};

// Exit status (kExitOk, kExitBadInput for an unwritable output path, kExitFailure when the
// plot tools are missing at run time).
int run_sim_campaign(const SimCampaignOptions& o);

}  // namespace deckhand::cli
