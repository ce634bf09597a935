#pragma once
// The trainer path of issue 9, from the PPM frames deckhand emits to the sticks the simulated
// vehicle's flight controller obeys: the transmitter reads the trainer port's channel widths
// and maps them back to stick positions with [ppm]'s channel order, end points, trims and
// reversing (rc::stick_from_width, the StickMapper's inverse), and the whole chain — encoder,
// transmitter, radio link, receiver, flight controller — delays them by a fixed latency. Without
// a trainer signal for longer than its timeout (deckhand stopped the pulse train, its failsafe
// "stop"), the transmitter sends the pilot's own sticks again, as a real one does.
//
// Value type; no allocation after construction; thread-bound.
#include <array>
#include <cstddef>
#include <cstdint>

#include "config/ppm_config.h"
#include "control/stick_command.h"
#include "rc/channel_frame.h"

namespace deckhand::sim {

struct TrainerLinkParams {
  double latency_s = 0.03;        // encoder + transmitter frame + radio + receiver + FC
  double signal_timeout_s = 0.1;  // no trainer frame this long: the pilot's sticks
  StickCommand pilot_sticks{};    // what the pilot holds meanwhile
};

class TrainerLink {
 public:
  static constexpr std::size_t kQueue = 64;  // frames in flight (64 × 22.5 ms > 1 s)

  TrainerLink(const PpmConfig& ppm, const TrainerLinkParams& p) noexcept;

  // A frame as the emitter sent it at t_ns (its start).
  void push(const ChannelFrame& frame, std::int64_t t_ns) noexcept;
  // The sticks the vehicle obeys at t_ns (call with non-decreasing times).
  StickCommand sticks_at(std::int64_t t_ns) noexcept;
  // What the pilot holds from now on (after a landing: the throttle closed).
  void set_pilot_sticks(const StickCommand& s) noexcept { p_.pilot_sticks = s; }
  // Whether the last sticks_at() came from deckhand (trainer) rather than the pilot.
  bool trainer_active() const noexcept { return trainer_active_; }
  std::uint64_t frames() const noexcept { return frames_; }
  std::uint64_t dropped() const noexcept { return dropped_; }  // queue full: oldest forgotten

 private:
  struct Entry {
    std::int64_t t_ns = 0;
    StickCommand sticks;
  };
  PpmConfig ppm_;
  TrainerLinkParams p_;
  std::int64_t latency_ns_;
  std::int64_t timeout_ns_;
  std::array<Entry, kQueue> queue_{};
  std::size_t head_ = 0, count_ = 0;
  Entry current_{};
  bool have_current_ = false;
  bool trainer_active_ = false;
  std::uint64_t frames_ = 0, dropped_ = 0;
};

}  // namespace deckhand::sim
