#pragma once
// Scenario files (config/scenarios/*.toml, docs/simulation.md): what `deckhand sim` flies — the
// vehicle, camera and target files, the daemon settings to fly with (defaults of
// config/deckhand.toml, overridden in a [daemon] table that has the daemon file's sections),
// the release state, the sensors' and trainer path's models, the deck's motion, the events and
// the metrics window. File paths are relative to the scenario file. Unknown keys and
// out-of-range values are errors naming the file, line and key.
#include <string>

#include "config/toml_reader.h"
#include "sim/dispersion.h"
#include "sim/goals.h"
#include "sim/sim_loop.h"

namespace deckhand::sim {

struct Scenario {
  std::string name;
  std::string path;  // the file it came from (empty when parsed from text)
  SimSettings settings;
  double metrics_from_s = 0.0;      // hover metrics over [metrics_from_s, duration]
  std::string metrics_from_origin;  // "FILE:LINE:COL: metrics_from_s", for messages
  Dispersion dispersion;            // [dispersion]: what a campaign varies from run to run
  bool has_dispersion = false;
  Goals goals;  // [goals]: the figures the scenario is judged by
};

Scenario read_scenario(TableReader& root, const std::string& dir);
Scenario load_scenario_file(const std::string& path);

}  // namespace deckhand::sim
