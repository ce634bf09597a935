#pragma once
// What `deckhand sim --runs N` writes (docs/simulation.md, "Campaigns"): the summary for the
// terminal, the summary JSON, one CSV row per run (its draws and its touchdown) and the target's
// outline for the touchdown plot. Numbers in shortest round-trip form; what never happened is
// `null` (JSON), "never" (text) or an empty cell (CSV). Free functions; reentrant.
#include <string>

#include "sim/campaign.h"
#include "sim/scenario_file.h"

namespace deckhand::sim {

struct CampaignInfo {
  std::string scenario;  // name
  std::string target;    // the target's name
  std::uint64_t seed = 1;
  const Goals* goals = nullptr;
  double load_1min = -1.0;  // the machine's load average at the end (< 0: unknown)
};

// The summary JSON. Everything that depends on the machine (jobs, wall and CPU time,
// sim_speed_x, the load, and the sim_speed_x goal) is in the trailing "timing" object, one
// value per line, so two campaigns of the same seed compare equal above it.
std::string campaign_json(const CampaignInfo& info, const CampaignSummary& s);
// Lines of "name value" for the terminal, the goals beside the figures.
std::string campaign_text(const CampaignInfo& info, const CampaignSummary& s);
// runs.csv: one row per run, in index order.
std::string runs_csv_header();
std::string runs_csv_row(const RunOutcome& o);
// outline.csv: the target's outline as polylines in the deck frame (x, y in metres, a blank
// `polyline` id per line) for plot-campaign.py.
std::string target_outline_csv(const TargetFile& target);

}  // namespace deckhand::sim
