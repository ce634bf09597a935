#pragma once
// Normalised stick commands: what the controller asks the transmitter's sticks to do. The PPM
// channel mapper (src/rc/) turns them into microseconds, with the radio's channel order, end
// points and reversing; nothing here knows about PPM.
//
//   collective  [0, 1]   0 = throttle fully down, 1 = fully up (thrust assumed linear in it)
//   roll        [-1, 1]  +1 = full right: roll right (φ > 0), accelerate toward +y body
//   pitch       [-1, 1]  +1 = full forward: nose down (θ < 0), accelerate toward +x body
//   yaw         [-1, 1]  +1 = full right: yaw clockwise seen from above (ψ increasing)
//   centre (0) on roll/pitch/yaw is the stick at rest.
//
// Value type; reentrant.
#include <algorithm>
#include <cmath>

namespace deckhand {

struct StickCommand {
  double collective = 0.0;
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;

  static StickCommand neutral(double collective) { return {collective, 0.0, 0.0, 0.0}; }
  bool finite() const {
    return std::isfinite(collective) && std::isfinite(roll) && std::isfinite(pitch) &&
           std::isfinite(yaw);
  }
  bool in_range() const {
    return finite() && collective >= 0.0 && collective <= 1.0 && std::fabs(roll) <= 1.0 &&
           std::fabs(pitch) <= 1.0 && std::fabs(yaw) <= 1.0;
  }
  // Into range; a non-finite channel becomes its rest position (collective 0).
  StickCommand clamped() const {
    auto c = [](double v, double lo, double hi, double rest) {
      return std::isfinite(v) ? std::clamp(v, lo, hi) : rest;
    };
    return {c(collective, 0.0, 1.0, 0.0), c(roll, -1.0, 1.0, 0.0), c(pitch, -1.0, 1.0, 0.0),
            c(yaw, -1.0, 1.0, 0.0)};
  }
  bool operator==(const StickCommand&) const = default;
};

}  // namespace deckhand
