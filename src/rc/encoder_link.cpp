#include "rc/encoder_link.h"

#include <algorithm>
#include <cmath>

namespace deckhand {

std::uint16_t EncoderLink::ns_to_ticks(std::int32_t width_ns) noexcept {
  // 500 ns per tick, rounded to nearest; widths are positive and far below 32.7 ms.
  const std::int64_t ticks = (static_cast<std::int64_t>(std::max(width_ns, 0)) + 250) / 500;
  return static_cast<std::uint16_t>(std::min<std::int64_t>(ticks, 0xFFFF));
}

std::optional<ppmlink_config> EncoderLink::make_config(const PpmConfig& c, std::string* why) {
  ppmlink_config l{};
  l.channel_count = static_cast<std::uint8_t>(c.channel_count);
  l.flags = static_cast<std::uint8_t>(
      (c.polarity == PpmPolarity::kIdleHigh ? PPMLINK_FLAG_IDLE_HIGH : 0u) |
      (c.failsafe_mode == PpmFailsafeMode::kStop ? PPMLINK_FLAG_FAILSAFE_STOP : 0u));
  const std::int64_t period_ticks = std::llround(c.frame_period_us * PPMLINK_TICKS_PER_US);
  l.frame_period_ticks =
      static_cast<std::uint16_t>(std::clamp<std::int64_t>(period_ticks, 0, 65535));
  l.separator_ticks = ns_to_ticks(us_to_ns(c.separator_us));
  // The encoder enforces one window for all channels: the union of the end points.
  double lo = 1e9;
  double hi = 0.0;
  for (const PpmChannelLimits& ch : c.channels) {
    lo = std::min(lo, ch.min_us);
    hi = std::max(hi, ch.max_us);
  }
  l.min_pulse_ticks = ns_to_ticks(us_to_ns(lo));
  l.max_pulse_ticks = ns_to_ticks(us_to_ns(hi));
  l.failsafe_timeout_ms = static_cast<std::uint16_t>(c.failsafe_timeout_ms);
  l.status_every_frames = static_cast<std::uint8_t>(c.status_every_frames);
  for (int i = 0; i < c.channel_count && i < static_cast<int>(c.channels.size()); ++i) {
    l.failsafe_ticks[static_cast<std::size_t>(i)] =
        ns_to_ticks(us_to_ns(c.channels[static_cast<std::size_t>(i)].failsafe_us));
  }
  if (period_ticks > 65535 || ppmlink_validate_config(&l) != PPMLINK_OK) {
    if (why != nullptr) {
      *why =
          "the PPM encoder accepts 1-16 channels, a 100-1000 us separator, pulses within "
          "500-2500 us at least 100 us longer than the separator, a frame period up to 32767 us "
          "leaving >= 3 ms of sync with every channel at max, and a failsafe timeout of "
          "20-10000 ms no shorter than one frame";
    }
    return std::nullopt;
  }
  return l;
}

EncoderLink::EncoderLink(const ppmlink_config& config) noexcept
    : config_(config), config_crc_(ppmlink_config_crc(&config)) {
  ppmlink_decoder_reset(&decoder_);
}

std::size_t EncoderLink::frame(std::size_t message_len, Packet& out) noexcept {
  return ppmlink_frame(message_.data(), message_len, out.data(), out.size());
}

std::size_t EncoderLink::config_packet(Packet& out) noexcept {
  ++stats_.configs_sent;
  return frame(ppmlink_build_config(seq_++, &config_, message_.data()), out);
}

std::size_t EncoderLink::channels_packet(const ChannelFrame& f, Packet& out) noexcept {
  if (f.count != config_.channel_count) {
    ++stats_.count_mismatch;
    return 0;
  }
  std::array<std::uint16_t, PPMLINK_MAX_CHANNELS> ticks{};
  for (int i = 0; i < f.count; ++i) {
    std::uint16_t t = ns_to_ticks(f.width_ns[static_cast<std::size_t>(i)]);
    if (t < config_.min_pulse_ticks || t > config_.max_pulse_ticks) {
      ++stats_.clamped_values;  // the encoder would refuse the whole packet
      t = std::clamp(t, config_.min_pulse_ticks, config_.max_pulse_ticks);
    }
    ticks[static_cast<std::size_t>(i)] = t;
  }
  ++stats_.channels_sent;
  return frame(ppmlink_build_channels(seq_++, ticks.data(), config_.channel_count, message_.data()),
               out);
}

std::size_t EncoderLink::status_request_packet(Packet& out) noexcept {
  return frame(ppmlink_build_status_request(seq_++, message_.data()), out);
}

int EncoderLink::receive(std::span<const std::uint8_t> bytes) noexcept {
  int decoded = 0;
  for (std::uint8_t b : bytes) {
    const std::uint8_t r = ppmlink_decoder_feed(&decoder_, b);
    if (r == PPMLINK_FEED_BAD) {
      ++stats_.bad_frames;
    } else if (r == PPMLINK_FEED_FRAME) {
      ppmlink_status s{};
      if (ppmlink_check(decoder_.buf, decoder_.len) == PPMLINK_OK &&
          decoder_.buf[0] == PPMLINK_MSG_STATUS &&
          ppmlink_parse_status(decoder_.buf, decoder_.len, &s) == PPMLINK_OK) {
        status_ = s;
        has_status_ = true;
        ++stats_.status_received;
        ++decoded;
      } else {
        ++stats_.bad_frames;
      }
      ppmlink_decoder_consumed(&decoder_);
    }
  }
  return decoded;
}

}  // namespace deckhand
