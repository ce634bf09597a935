#pragma once
// From the controller's normalised outputs to trainer-port channel widths: channel order
// (AETR, TAER, ...), end points, trims and reversing from [ppm], plus the mode and arm channels.
//
// Input ranges (values outside are clamped and counted; NaN/inf put that channel at its
// failsafe value and are counted):
//   collective  [0, 1]   0 = lowest collective/throttle
//   roll        [-1, 1]  +1 = full right roll (right side down, +x rotation in FRD)
//   pitch       [-1, 1]  +1 = stick fully forward: nose down (a −y rotation in FRD), as the
//                        controller's StickCommand (control/stick_command.h) means it
//   yaw         [-1, 1]  +1 = full yaw right (nose turns right seen from above, +z in FRD)
// An input of +1 gives max_us, -1 gives min_us (collective 0 → min_us), 0 gives the centre
// (min_us + max_us) / 2 + trim_us; `reversed` swaps the ends. Transmitters that want the
// opposite sense (e.g. elevator) are configured with `reversed`, not by changing these signs.
//
// Thread-bound to the PPM thread; map() never allocates.
#include <array>
#include <cstdint>

#include "config/ppm_config.h"
#include "rc/channel_frame.h"

namespace deckhand {

struct TransmitterInputs {
  double collective = 0.0;
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
  bool armed = false;
  std::uint8_t mode = 0;  // index into [ppm].mode_us
};

struct MapperStats {
  std::uint64_t frames = 0;
  std::uint64_t clamped = 0;    // values that hit an end point (input out of range or trim)
  std::uint64_t nonfinite = 0;  // NaN/inf inputs replaced by the failsafe value
  std::uint64_t bad_mode = 0;   // mode index without a mode_us entry (mode 0 sent instead)
  std::array<std::uint64_t, ChannelFrame::kMaxChannels> clamped_per_channel{};
};

// The mapper's inverse for one stick function f (0 roll, 1 pitch, 2 collective [0, 1], 3 yaw):
// the normalised value that [ppm]'s mapping sends as `width_us`, unclamped (a receiver read-back
// or the simulator's transmitter). Reentrant.
double stick_from_width(const PpmConfig& ppm, int f, double width_us) noexcept;

class StickMapper {
 public:
  // `config` must have passed validate_ppm_config.
  explicit StickMapper(const PpmConfig& config);

  void map(const TransmitterInputs& command, ChannelFrame& out) noexcept;
  // The per-channel failsafe values (what the encoder holds in failsafe-hold mode).
  const ChannelFrame& failsafe_frame() const noexcept { return failsafe_; }
  // Every channel at its neutral: sticks centred, collective at min, disarmed, mode 0.
  ChannelFrame neutral_frame() const noexcept;
  const MapperStats& stats() const noexcept { return stats_; }

 private:
  struct Channel {
    double min_us;
    double max_us;
    double centre_us;
    double half_range_us;
    bool reversed;
  };
  std::int32_t stick(int channel, double u) noexcept;
  std::int32_t clamp_us(int channel, double us) noexcept;

  int count_;
  std::array<Channel, ChannelFrame::kMaxChannels> channels_{};
  std::array<int, 4> stick_channel_;
  int mode_channel_;
  int arm_channel_;
  std::array<double, 8> mode_us_{};
  int mode_count_;
  double arm_us_;
  double disarm_us_;
  ChannelFrame failsafe_;
  MapperStats stats_;
};

}  // namespace deckhand
