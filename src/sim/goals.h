#pragma once
// The [goals] table of a scenario file (issue 20, item 5): the figures a flight or a campaign is
// judged by, so that every report prints the goal beside the figure and says whether it was met.
//
//   [goals]
//   lateral_rms_m = 0.01            # one flight (deckhand sim): upper bounds ...
//   touchdown_offset_p95_m = 0.03   # a campaign (deckhand sim --runs N) ...
//   landed_fraction = 0.99          # ... lower bounds for landed_fraction and sim_speed_x
//
// Keys are the metric names with their SI unit; unknown keys are errors naming file, line and
// key. Value type; reentrant.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/toml_reader.h"

namespace deckhand::sim {

struct Goal {
  std::string key;
  double bound = 0.0;
  bool at_least = false;  // a lower bound (landed_fraction, sim_speed_x); else an upper one

  bool met(double value) const noexcept { return at_least ? value >= bound : value <= bound; }
};

class Goals {
 public:
  static Goals read(TableReader& t);

  const Goal* find(std::string_view key) const noexcept;
  const std::vector<Goal>& all() const noexcept { return goals_; }
  bool empty() const noexcept { return goals_.empty(); }
  // " (goal < 1 cm)" for the text reports: the bound times `scale` in `unit`; empty without a
  // goal for `key`. With a value: " (goal < 1 cm: met)" or "...: missed".
  std::string describe(std::string_view key, double scale, const char* unit,
                       std::optional<double> value = std::nullopt) const;

 private:
  std::vector<Goal> goals_;
};

// Every key [goals] accepts, for its reader and the documentation.
const std::vector<std::string_view>& goal_keys();

}  // namespace deckhand::sim
