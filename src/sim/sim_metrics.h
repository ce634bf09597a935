#pragma once
// What a simulated flight is judged by (issue 9): hover accuracy, settling, yaw, time to
// failsafe, touchdown — and the per-cycle CSV `deckhand sim --csv` writes. Free functions over a
// SimResult; reentrant.
#include <string>

#include "sim/goals.h"
#include "sim/sim_loop.h"

namespace deckhand::sim {

// Times of things that did not happen are < 0 here ("never" in the text, null in JSON).
struct SimMetrics {
  // Window of the hover figures: [from_s, to_s] while airborne (up to the first touchdown; the
  // seconds resting on the deck after a landing are not hovering). to_s < from_s: empty.
  double from_s = 0.0, to_s = 0.0;
  std::size_t samples = 0;  // flight-core cycles in the window
  // Truth, in the level frame at the deck centre (= the deck frame on a still, level deck).
  double lateral_rms_m = 0.0;  // from the deck centre's vertical
  double lateral_max_m = 0.0;
  double height_rms_m = 0.0;  // truth, from the hover height
  double yaw_rms_rad = 0.0;
  double estimate_rms_m = 0.0;  // estimate − truth, lateral
  // First time after which the lateral error stays under 2 cm to the end (< 0: never).
  double settle_s = -1.0;
  double first_hover_s = -1.0;     // first cycle in HOVER
  double first_failsafe_s = -1.0;  // first cycle in FAILSAFE
  double first_lost_s = -1.0;      // first cycle in TARGET_LOST
  // The failsafe scenarios: what the first sensor event led to, and when.
  double first_event_s = -1.0;       // the scenario's first occlusion, stall or dropout
  double first_handback_s = -1.0;    // first STANDBY after deckhand had flown
  double time_to_failsafe_s = -1.0;  // the event that led to it → FAILSAFE or hand-back
  double reacquired_s = -1.0;        // first HOVER after the first TARGET_LOST
  double lost_lateral_max_m = 0.0;   // truth, while TARGET_LOST or FAILSAFE
  double trainer_released_s = -1.0;  // first cycle the transmitter went back to the pilot
  flight::FlightMode final_mode = flight::FlightMode::kDisarmed;
  // The blind end of a landing: the last vision position update the estimator accepted before
  // the first touchdown, the seconds from it to the touchdown and the truth's height over the
  // deck centre then (< 0: no touchdown, or no vision before it). Over a moving deck the
  // estimate coasts those seconds on the IMU with the deck's motion unmodelled.
  double last_vision_s = -1.0;
  double blind_s = -1.0;
  double blind_from_m = -1.0;
  // NIS of the estimator's updates over [from_s, end] (issue 18, estimation/nis.h).
  est::NisCounters nis;
};

SimMetrics compute_metrics(const SimResult& r, double from_s, double hover_height_m);
// Lines of "name value unit" for the terminal; "never" for what did not happen, and the goal
// beside each figure the scenario's [goals] states.
std::string format_metrics(const SimMetrics& m, const SimResult& r, const Goals* goals = nullptr);
// One row per flight-core cycle: truth, estimate, mode, sticks, deck.
std::string records_csv(const SimResult& r);

}  // namespace deckhand::sim
