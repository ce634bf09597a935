#pragma once
// The start of a vision fusion shared by both filters: wait for gravity before the first pose
// (unless vision measured roll/pitch), initialise on the first pose, re-initialise after a long
// loss. Header-only, reentrant.
#include "estimation/ekf_config.h"
#include "estimation/samples.h"

namespace deckhand::est {

// True when the measurement was consumed here (waiting, initialisation or reset); the filter
// then returns without an update. `initialise(keep_state)` is the filter's own.
template <typename State, typename Initialise>
bool vision_start_or_reset(State& s, const VisionSample& m, const EkfConfig& config,
                           Initialise&& initialise) {
  // Single accelerometer samples are far too noisy for gravity: wait for a window's average.
  if (!s.have_accel || (!s.initialised && (m.flags & kFlagAttitudeFromVision) == 0 &&
                        s.accel_window_s < config.gravity_window_s)) {
    ++s.counters.vision_waiting_for_imu;
    return true;
  }
  if (!s.initialised) {
    initialise(false);
    ++s.counters.initialisations;
    return true;
  }
  if (static_cast<double>(m.t_ns - s.t_last_vision_ns) * 1e-9 > config.reset_after_loss_s) {
    initialise(true);
    ++s.counters.resets_after_loss;
    return true;
  }
  return false;
}

}  // namespace deckhand::est
