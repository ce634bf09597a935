#pragma once
// The pilot's side of the flight modes (docs/ekf.md, "Pilot input"): the vehicle's RC receiver
// read back (SBUS, [pilot]) turned into the FlightInputs the mode machine takes.
//
// The trainer-port setup decides what the receiver shows. The pilot's transmitter is the master:
// its switches (arm, engage, land) stay its own, while the stick channels carry deckhand's
// commands for as long as the pilot holds the trainer switch. So:
//   - arm / engage / land: a switch channel above switch_high_us is "on"; arm off = disarm.
//   - pilot override: while deckhand commands, a stick channel that differs from what deckhand
//     sent by more than override_threshold (normalised stick units) for override_time_s — the
//     pilot let go of the trainer switch, or took the sticks some other way.
//   - link lost (no frame for timeout_ms, or the receiver's failsafe flag): the last good
//     switches are held (deckhand keeps landing if it was; nothing new is armed or engaged) and
//     no override is derived; counted.
// Value types and a thread-bound interpreter (dh-estimator); nothing allocates after start-up.
#include <array>
#include <cstdint>

#include "config/ppm_config.h"
#include "control/stick_command.h"
#include "flight/flight_modes.h"
#include "flight/pilot_config.h"

namespace deckhand::flight {

// One receiver frame as the pilot thread hands it on.
struct PilotFrame {
  static constexpr int kMaxChannels = 16;
  std::int64_t t_ns = 0;  // receive time, CLOCK_MONOTONIC (0: none yet)
  bool failsafe = false;  // the receiver lost the transmitter
  int count = 0;
  std::array<double, kMaxChannels> width_us{};
};

struct PilotStats {
  std::uint64_t frames = 0;
  std::uint64_t link_losses = 0;  // transitions into "lost"
  std::uint64_t overrides = 0;    // override episodes detected
};

class PilotInterpreter {
 public:
  PilotInterpreter(const PilotConfig& pilot, const PpmConfig& ppm);

  // `frame`: the newest receiver frame (may be the same as last time). `commanded`: the sticks
  // deckhand sent last and whether it is commanding. Fills the pilot fields of `in` (arm,
  // disarm, engage, land, override); leaves t_ns, realtime_ok and touchdown alone.
  void apply(const PilotFrame& frame, std::int64_t now_ns, const StickCommand& commanded,
             bool commanding, FlightInputs& in) noexcept;

  bool link_ok() const noexcept { return link_ok_; }
  const PilotStats& stats() const noexcept { return stats_; }
  // Normalised stick value of function f (0 roll, 1 pitch, 2 collective [0, 1], 3 yaw) that the
  // PPM mapping would have sent as `width_us`: the stick mapper's inverse.
  double stick_from_width(int f, double width_us) const noexcept;

 private:
  bool high(const PilotFrame& f, int channel) const noexcept;

  PilotConfig pilot_;
  PpmConfig ppm_;
  bool link_ok_ = false;
  bool arm_ = false, engage_ = false, land_ = false;  // the last good switches
  std::int64_t last_frame_ns_ = 0;
  std::int64_t deviating_since_ns_ = -1;
  bool override_ = false;
  PilotStats stats_;
};

}  // namespace deckhand::flight
