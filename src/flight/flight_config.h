#pragma once
// [flight] section: the landing sequence's heights, speeds and timeouts, and the failsafe
// action. Inline reader (deckhand_config needs no link dependency on this library).
// Value type; reentrant.
#include <cstdint>

#include "config/toml_reader.h"

namespace deckhand {

enum class FailsafeAction : std::uint8_t {
  kHold,   // level attitude, hold altitude on the estimator, keep looking
  kClimb,  // level attitude, climb (a wider view) up to climb_height_m, keep looking
  kPilot,  // hand back to the pilot at once
};

struct FlightConfig {
  double hover_height_m = 0.6;        // above the target, where HOVER settles
  double approach_speed_m_s = 0.3;    // set-point speed toward the hover point
  double descent_speed_m_s = 0.15;    // DESCEND
  double land_height_m = 0.35;        // DESCEND → LAND (moiré MT-1 needs ≥ 0.30 m to see)
  double land_speed_m_s = 0.1;        // LAND: final descent, estimator and range only
  double touchdown_height_m = 0.06;   // LAND → DISARMED when this low ...
  double touchdown_speed_m_s = 0.05;  // ... and slower than this ...
  double touchdown_time_s = 0.5;      // ... for this long; or, when the estimate is off (the last
  // of the descent is blind), on contact: still, the set-point below the vehicle, and the height
  // loop asking this much less than the hover collective (it is pressing on the deck)
  double touchdown_collective_drop = 0.15;
  double lock_time_s = 0.5;         // ACQUIRE → HOVER after tracking this long ...
  double lock_sigma_m = 0.05;       // ... with every position σ below this
  double acquire_timeout_s = 15.0;  // ACQUIRE → STANDBY (no target)
  double lost_after_s = 0.3;        // no vision this long in HOVER/DESCEND → TARGET_LOST
  double coast_time_s = 1.0;        // TARGET_LOST coasts on the estimator this long
  // DESCEND → LAND instead of TARGET_LOST when vision is lost below this height while a deck
  // plane from the range camera was accepted within lost_after_s (0: never).
  double deck_takeover_height_m = 1.0;
  FailsafeAction failsafe = FailsafeAction::kClimb;
  double climb_speed_m_s = 0.3;
  double climb_height_m = 0.5;  // above the height where the target was lost
  double failsafe_max_s = 8.0;  // FAILSAFE → STANDBY (pilot) after this long
  double land_max_s = 30.0;     // LAND → STANDBY (pilot) when no touchdown ends it this long
  // No IMU sample this long while engaged → STANDBY (pilot); engaging is refused meanwhile.
  double imu_lost_after_s = 0.25;
};

inline const char* to_string(FailsafeAction a) noexcept {
  switch (a) {
    case FailsafeAction::kHold: return "hold";
    case FailsafeAction::kClimb: return "climb";
    case FailsafeAction::kPilot: return "pilot";
  }
  return "?";
}

inline FlightConfig read_flight_config(TableReader& t) {
  FlightConfig c;
  c.hover_height_m = t.number_or("hover_height_m", c.hover_height_m, 0.1, 10.0);
  c.approach_speed_m_s = t.number_or("approach_speed_m_s", c.approach_speed_m_s, 0.01, 5.0);
  c.descent_speed_m_s = t.number_or("descent_speed_m_s", c.descent_speed_m_s, 0.01, 2.0);
  c.land_height_m = t.number_or("land_height_m", c.land_height_m, 0.0, 10.0);
  if (c.land_height_m >= c.hover_height_m) {
    t.fail("land_height_m", "must be below hover_height_m");
  }
  c.land_speed_m_s = t.number_or("land_speed_m_s", c.land_speed_m_s, 0.01, 2.0);
  c.touchdown_height_m = t.number_or("touchdown_height_m", c.touchdown_height_m, 0.0, 1.0);
  c.touchdown_speed_m_s = t.number_or("touchdown_speed_m_s", c.touchdown_speed_m_s, 0.001, 1.0);
  c.touchdown_time_s = t.number_or("touchdown_time_s", c.touchdown_time_s, 0.0, 10.0);
  c.touchdown_collective_drop =
      t.number_or("touchdown_collective_drop", c.touchdown_collective_drop, 0.01, 0.9);
  c.lock_time_s = t.number_or("lock_time_s", c.lock_time_s, 0.0, 10.0);
  c.lock_sigma_m = t.number_or("lock_sigma_m", c.lock_sigma_m, 1e-4, 1.0);
  c.acquire_timeout_s = t.number_or("acquire_timeout_s", c.acquire_timeout_s, 0.1, 600.0);
  c.lost_after_s = t.number_or("lost_after_s", c.lost_after_s, 0.01, 10.0);
  c.coast_time_s = t.number_or("coast_time_s", c.coast_time_s, 0.0, 10.0);
  c.deck_takeover_height_m =
      t.number_or("deck_takeover_height_m", c.deck_takeover_height_m, 0.0, 10.0);
  const std::string a = t.choice_or("failsafe", "climb", {"hold", "climb", "pilot"});
  c.failsafe = a == "hold" ? FailsafeAction::kHold
                           : (a == "pilot" ? FailsafeAction::kPilot : FailsafeAction::kClimb);
  c.climb_speed_m_s = t.number_or("climb_speed_m_s", c.climb_speed_m_s, 0.01, 5.0);
  c.climb_height_m = t.number_or("climb_height_m", c.climb_height_m, 0.0, 10.0);
  c.failsafe_max_s = t.number_or("failsafe_max_s", c.failsafe_max_s, 0.1, 600.0);
  c.land_max_s = t.number_or("land_max_s", c.land_max_s, 1.0, 600.0);
  c.imu_lost_after_s = t.number_or("imu_lost_after_s", c.imu_lost_after_s, 0.01, 5.0);
  t.finish();
  return c;
}

}  // namespace deckhand
