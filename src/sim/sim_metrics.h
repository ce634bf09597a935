#pragma once
// What a simulated flight is judged by (issue 9): hover accuracy, settling, yaw, time to
// failsafe, touchdown — and the per-cycle CSV `deckhand sim --csv` writes. Free functions over a
// SimResult; reentrant.
#include <string>

#include "sim/sim_loop.h"

namespace deckhand::sim {

struct SimMetrics {
  double from_s = 0.0, to_s = 0.0;  // window of the hover figures
  double lateral_rms_m = 0.0;       // truth, from the target centre
  double lateral_max_m = 0.0;
  double height_rms_m = 0.0;  // truth, from the hover height
  double yaw_rms_rad = 0.0;
  double estimate_rms_m = 0.0;  // estimate − truth, lateral
  // First time after which the lateral error stays under 2 cm to the end (< 0: never).
  double settle_s = -1.0;
  double first_hover_s = -1.0;     // first cycle in HOVER
  double first_failsafe_s = -1.0;  // first cycle in FAILSAFE
  double first_lost_s = -1.0;      // first cycle in TARGET_LOST
  flight::FlightMode final_mode = flight::FlightMode::kDisarmed;
};

SimMetrics compute_metrics(const SimResult& r, double from_s, double hover_height_m);
// Lines of "name value" for the terminal.
std::string format_metrics(const SimMetrics& m, const SimResult& r);
// One row per flight-core cycle: truth, estimate, mode, sticks, deck.
std::string records_csv(const SimResult& r);

}  // namespace deckhand::sim
