#include "sim/goals.h"

#include <algorithm>

#include "sim/number_text.h"

namespace deckhand::sim {
namespace {

// Lower bounds; every other key is an upper bound.
bool goal_is_lower_bound(std::string_view key) {
  return key == "landed_fraction" || key == "sim_speed_x";
}

}  // namespace

const std::vector<std::string_view>& goal_keys() {
  static const std::vector<std::string_view> keys = {
      // One flight (sim_metrics.h).
      "lateral_rms_m", "lateral_max_m", "height_rms_m", "yaw_rms_deg", "estimate_rms_m", "settle_s",
      "time_to_failsafe_s", "touchdown_offset_m", "touchdown_speed_m_s", "touchdown_tilt_deg",
      // A campaign (campaign.h).
      "landed_fraction", "crashes", "failsafes", "touchdown_offset_p95_m",
      "touchdown_speed_p95_m_s", "touchdown_tilt_p95_deg", "time_to_land_p95_s", "sim_speed_x"};
  return keys;
}

Goals Goals::read(TableReader& t) {
  Goals g;
  for (const std::string& key : t.keys()) {
    const auto& keys = goal_keys();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      continue;  // finish() names it
    }
    Goal goal;
    goal.key = key;
    goal.bound = t.number(key, 0.0, 1e9);
    goal.at_least = goal_is_lower_bound(key);
    if (key == "landed_fraction" && goal.bound > 1.0) {
      t.fail(key, "is a fraction of the runs: 0 … 1");
    }
    g.goals_.push_back(goal);
  }
  t.finish();
  return g;
}

const Goal* Goals::find(std::string_view key) const noexcept {
  for (const Goal& g : goals_) {
    if (g.key == key) {
      return &g;
    }
  }
  return nullptr;
}

std::string Goals::describe(std::string_view key, double scale, const char* unit,
                            std::optional<double> value) const {
  const Goal* g = find(key);
  if (g == nullptr) {
    return {};
  }
  std::string out =
      std::string(" (goal ") + (g->at_least ? ">= " : "<= ") + shortest_sig(g->bound * scale, 10);
  if (unit != nullptr && *unit != '\0') {
    out += std::string(" ") + unit;
  }
  if (value) {
    out += g->met(*value) ? ": met" : ": missed";
  }
  return out + ")";
}

}  // namespace deckhand::sim
