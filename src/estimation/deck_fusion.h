#pragma once
// What both filters do with a range-camera deck plane before their own update: the limits a
// sample must pass and the noise it is fused with. Reentrant (pure functions).
#include <algorithm>
#include <cmath>

#include "estimation/ekf_config.h"
#include "estimation/samples.h"

namespace deckhand::est {

inline bool deck_sample_valid(const DeckPlaneSample& m, const EkfConfig& c) noexcept {
  return std::isfinite(m.height_m) && std::isfinite(m.roll_rad) && std::isfinite(m.pitch_rad) &&
         m.sigma.allFinite() && m.height_m > 0.0 && std::abs(m.roll_rad) <= c.deck_max_tilt_rad &&
         std::abs(m.pitch_rad) <= c.deck_max_tilt_rad;
}

// 1σ of (height, roll, pitch), floored.
inline Vec3 deck_sample_sigma(const DeckPlaneSample& m, const EkfConfig& c) noexcept {
  return Vec3(std::max(m.sigma(0), c.deck_sigma_min_m),
              std::max(m.sigma(1), c.deck_tilt_sigma_min_rad),
              std::max(m.sigma(2), c.deck_tilt_sigma_min_rad));
}

}  // namespace deckhand::est
