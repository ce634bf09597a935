#include "rc/stick_mapper.h"

#include <algorithm>
#include <cmath>

namespace deckhand {

double stick_from_width(const PpmConfig& ppm, int f, double width_us) noexcept {
  const int ch = ppm.stick_channel[static_cast<std::size_t>(f)];
  const PpmChannelLimits& c = ppm.channels[static_cast<std::size_t>(ch)];
  const double centre = 0.5 * (c.min_us + c.max_us) + c.trim_us;
  const double half = 0.5 * (c.max_us - c.min_us);
  double u = half > 0.0 ? (width_us - centre) / half : 0.0;
  if (c.reversed) {
    u = -u;
  }
  return f == 2 ? 0.5 * (u + 1.0) : u;
}

StickMapper::StickMapper(const PpmConfig& config)
    : count_(config.channel_count),
      stick_channel_(config.stick_channel),
      mode_channel_(config.mode_channel),
      arm_channel_(config.arm_channel),
      mode_count_(static_cast<int>(std::min<std::size_t>(config.mode_us.size(), 8))),
      arm_us_(config.arm_us),
      disarm_us_(config.disarm_us) {
  failsafe_.count = count_;
  for (int i = 0; i < count_; ++i) {
    const PpmChannelLimits& l = config.channels[static_cast<std::size_t>(i)];
    Channel& c = channels_[static_cast<std::size_t>(i)];
    c.min_us = l.min_us;
    c.max_us = l.max_us;
    c.centre_us = 0.5 * (l.min_us + l.max_us) + l.trim_us;
    c.half_range_us = 0.5 * (l.max_us - l.min_us);
    c.reversed = l.reversed;
    failsafe_.width_ns[static_cast<std::size_t>(i)] = us_to_ns(l.failsafe_us);
  }
  for (int m = 0; m < mode_count_; ++m) {
    mode_us_[static_cast<std::size_t>(m)] = config.mode_us[static_cast<std::size_t>(m)];
  }
}

std::int32_t StickMapper::clamp_us(int channel, double us) noexcept {
  const Channel& c = channels_[static_cast<std::size_t>(channel)];
  if (us < c.min_us || us > c.max_us) {
    ++stats_.clamped;
    ++stats_.clamped_per_channel[static_cast<std::size_t>(channel)];
    us = std::clamp(us, c.min_us, c.max_us);
  }
  return us_to_ns(us);
}

std::int32_t StickMapper::stick(int channel, double u) noexcept {
  if (!std::isfinite(u)) {
    ++stats_.nonfinite;
    return failsafe_.width_ns[static_cast<std::size_t>(channel)];
  }
  const Channel& c = channels_[static_cast<std::size_t>(channel)];
  if (c.reversed) {
    u = -u;
  }
  // Out-of-range inputs are clamped at the end point below, where the count is kept; a huge
  // input must not overflow on the way.
  u = std::clamp(u, -2.0, 2.0);
  return clamp_us(channel, c.centre_us + u * c.half_range_us);
}

void StickMapper::map(const TransmitterInputs& command, ChannelFrame& out) noexcept {
  ++stats_.frames;
  out.count = count_;
  for (int i = 0; i < count_; ++i) {
    out.width_ns[static_cast<std::size_t>(i)] =
        us_to_ns(channels_[static_cast<std::size_t>(i)].centre_us);
  }
  const double inputs[4] = {command.roll, command.pitch, 2.0 * command.collective - 1.0,
                            command.yaw};
  for (int f = 0; f < 4; ++f) {
    const int ch = stick_channel_[static_cast<std::size_t>(f)];
    out.width_ns[static_cast<std::size_t>(ch)] = stick(ch, inputs[f]);
  }
  if (mode_channel_ >= 0) {
    int m = command.mode;
    if (m >= mode_count_) {
      ++stats_.bad_mode;
      m = 0;
    }
    out.width_ns[static_cast<std::size_t>(mode_channel_)] =
        clamp_us(mode_channel_, mode_us_[static_cast<std::size_t>(m)]);
  }
  if (arm_channel_ >= 0) {
    out.width_ns[static_cast<std::size_t>(arm_channel_)] =
        clamp_us(arm_channel_, command.armed ? arm_us_ : disarm_us_);
  }
}

ChannelFrame StickMapper::neutral_frame() const noexcept {
  StickMapper copy = *this;
  ChannelFrame f;
  copy.map(TransmitterInputs{}, f);
  return f;
}

}  // namespace deckhand
