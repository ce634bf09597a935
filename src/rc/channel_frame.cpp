#include "rc/channel_frame.h"

#include <cmath>

namespace deckhand {

std::int32_t us_to_ns(double us) noexcept {
  return static_cast<std::int32_t>(std::llround(us * 1000.0));
}

PpmTiming ppm_timing(const PpmConfig& c) noexcept {
  PpmTiming t;
  t.period_ns = std::llround(c.frame_period_us * 1000.0);
  t.separator_ns = us_to_ns(c.separator_us);
  t.idle_high = c.polarity == PpmPolarity::kIdleHigh;
  return t;
}

}  // namespace deckhand
