#include "flight/pilot_input.h"

#include <algorithm>
#include <cmath>

#include "rc/stick_mapper.h"

namespace deckhand::flight {

PilotInterpreter::PilotInterpreter(const PilotConfig& pilot, const PpmConfig& ppm)
    : pilot_(pilot), ppm_(ppm) {}

double PilotInterpreter::stick_from_width(int f, double width_us) const noexcept {
  return deckhand::stick_from_width(ppm_, f, width_us);
}

bool PilotInterpreter::high(const PilotFrame& f, int channel) const noexcept {
  return channel > 0 && channel <= f.count &&
         f.width_us[static_cast<std::size_t>(channel - 1)] > pilot_.switch_high_us;
}

void PilotInterpreter::apply(const PilotFrame& frame, std::int64_t now_ns,
                             const StickCommand& commanded, bool commanding,
                             FlightInputs& in) noexcept {
  if (frame.t_ns != 0 && frame.t_ns != last_frame_ns_) {
    last_frame_ns_ = frame.t_ns;
    ++stats_.frames;
  }
  const bool fresh = last_frame_ns_ != 0 &&
                     static_cast<double>(now_ns - last_frame_ns_) <= pilot_.timeout_ms * 1e6;
  const bool ok = fresh && !frame.failsafe;
  if (link_ok_ && !ok) {
    ++stats_.link_losses;
  }
  link_ok_ = ok;
  if (ok) {
    arm_ = high(frame, pilot_.arm_channel) || pilot_.arm_channel == 0;
    engage_ = high(frame, pilot_.engage_channel);
    land_ = high(frame, pilot_.land_channel);
  }
  // Lost: the last good switches stand, but a held arm/engage is not a new edge (the machine
  // acts on rising edges) and a held "off" does not disarm anything new.
  in.arm_request = arm_;
  in.disarm_request = ok && !arm_;
  in.engage_request = engage_;
  in.land_request = land_;

  bool deviating = false;
  if (ok && commanding) {
    const double sent[4] = {commanded.roll, commanded.pitch, commanded.collective, commanded.yaw};
    for (int f = 0; f < 4; ++f) {
      const int ch = ppm_.stick_channel[static_cast<std::size_t>(f)];
      if (ch >= frame.count) {
        continue;
      }
      const double seen = stick_from_width(f, frame.width_us[static_cast<std::size_t>(ch)]);
      // Collective is [0, 1]: scale its difference to the same full-throw units as the others.
      const double diff =
          std::fabs(seen - std::clamp(sent[f], f == 2 ? 0.0 : -1.0, 1.0)) * (f == 2 ? 2.0 : 1.0);
      deviating = deviating || diff > pilot_.override_threshold;
    }
  }
  if (deviating) {
    if (deviating_since_ns_ < 0) {
      deviating_since_ns_ = now_ns;
    }
  } else {
    deviating_since_ns_ = -1;
  }
  const bool over =
      deviating_since_ns_ >= 0 &&
      static_cast<double>(now_ns - deviating_since_ns_) * 1e-9 >= pilot_.override_time_s;
  if (over && !override_) {
    ++stats_.overrides;
  }
  override_ = over;
  in.pilot_override = over;
}

}  // namespace deckhand::flight
