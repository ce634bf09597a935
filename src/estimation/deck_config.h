#pragma once
// [deck_motion] section: a moving deck (a ship's, Lin et al.). When `moving` is on, the flight
// core measures the deck's tilt from each vision pose and the IMU's own gravity-referenced
// attitude, flies in the level frame at the deck centre instead of the deck frame itself, and
// lands in a predicted quiescent period. Off (the default), the target is taken to be level and
// still, as MT-1 on a floor is.
//
// Inline reader, as for [ekf] (config/daemon_config.cpp reads every section). Value type.
#include "config/toml_reader.h"
#include "geometry/pose.h"

namespace deckhand {

struct DeckMotionConfig {
  bool moving = false;
  double sample_rate_hz = 2.0;  // the tilt series the predictor fits (binned means)
  double history_s = 30.0;      // ... over this much of the past
  double min_history_s = 10.0;  // no prediction (no landing on a moving deck) before this much
  int ar_order = 4;             // autoregressive order: 2 per sinusoidal component
  double touchdown_max_tilt_rad = deg_to_rad(3.0);  // the quiescent period's bound
  double lull_margin_s = 1.0;  // the predicted lull must outlast the final descent this long
  // Waiting in LAND longer than this, the lull's bound grows from touchdown_max_tilt to twice it
  // over as long again (0: it never grows). A deck that never calms to the bound — roll 4–5° in
  // campaign-deck, the prediction's worst over the descent 3.2–4.5° for 30 s (seed 1 run 73) —
  // is landed on in a calm predicted window instead of handed back to the pilot at
  // flight.land_max_s; one that does calm within it is waited for as before.
  double lull_patience_s = 12.0;
  double attitude_max_age_s = 0.3;  // IMU attitude this close to a frame's capture, or skip it

  std::size_t history_slots() const {
    return static_cast<std::size_t>(sample_rate_hz * history_s) + 1;
  }
};

inline DeckMotionConfig read_deck_motion_config(TableReader& t) {
  DeckMotionConfig c;
  c.moving = t.boolean_or("moving", c.moving);
  c.sample_rate_hz = t.number_or("sample_rate_hz", c.sample_rate_hz, 0.5, 50.0);
  c.history_s = t.number_or("history_s", c.history_s, 2.0, 60.0);
  c.min_history_s = t.number_or("min_history_s", c.min_history_s, 1.0, c.history_s);
  c.ar_order = static_cast<int>(t.integer_or("ar_order", c.ar_order, 2, 8));
  c.touchdown_max_tilt_rad = deg_to_rad(
      t.number_or("touchdown_max_tilt_deg", rad_to_deg(c.touchdown_max_tilt_rad), 0.1, 30.0));
  c.lull_margin_s = t.number_or("lull_margin_s", c.lull_margin_s, 0.0, 10.0);
  c.lull_patience_s = t.number_or("lull_patience_s", c.lull_patience_s, 0.0, 600.0);
  c.attitude_max_age_s = t.number_or("attitude_max_age_s", c.attitude_max_age_s, 0.005, 1.0);
  if (c.history_slots() > 3001) {
    t.fail("history_s", "sample_rate_hz × history_s must be at most 3000");
  }
  t.finish();
  return c;
}

}  // namespace deckhand
