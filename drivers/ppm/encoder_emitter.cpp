#include "drivers/ppm/encoder_emitter.h"

#include <cerrno>

namespace deckhand {

EncoderEmitter::EncoderEmitter(std::unique_ptr<ByteStream> stream,
                               const ppmlink_config& config) noexcept
    : stream_(std::move(stream)), link_(config), generation_(stream_->generation()) {}

std::int64_t EncoderEmitter::frame_period_ns() const noexcept {
  return static_cast<std::int64_t>(link_.config().frame_period_ticks) * 1000 / PPMLINK_TICKS_PER_US;
}

int EncoderEmitter::send(std::size_t len) noexcept {
  const ssize_t n = stream_->write_some({packet_.data(), len});
  if (n < 0) {
    ++stats_.errors;
    stats_.last_errno = static_cast<int>(-n);
    return static_cast<int>(n);
  }
  if (static_cast<std::size_t>(n) != len) {
    // The rest is lost; the encoder drops the truncated frame at the next delimiter.
    ++stats_.short_writes;
    return -EAGAIN;
  }
  return 0;
}

int EncoderEmitter::emit(const ChannelFrame& frame, std::int64_t) noexcept {
  if (stream_->generation() != generation_) {
    generation_ = stream_->generation();
    link_.forget_status();
    frames_since_config_ = kConfigRetryFrames;
  }
  if (!link_.encoder_configured() && ++frames_since_config_ >= kConfigRetryFrames) {
    frames_since_config_ = 0;
    if (const int rc = send(link_.config_packet(packet_)); rc != 0) {
      return rc;
    }
  }
  const std::size_t len = link_.channels_packet(frame, packet_);
  if (len == 0) {
    ++stats_.errors;
    return -EINVAL;  // the channel count differs from the configuration
  }
  const int rc = send(len);
  if (rc == 0) {
    ++stats_.frames;
  }
  return rc;
}

void EncoderEmitter::poll() noexcept {
  for (int i = 0; i < 4; ++i) {
    const ssize_t n = stream_->read_some(rx_);
    if (n <= 0) {
      if (n < 0) {
        ++stats_.errors;
        stats_.last_errno = static_cast<int>(-n);
      }
      return;
    }
    link_.receive({rx_.data(), static_cast<std::size_t>(n)});
  }
}

EmitterStats EncoderEmitter::stats() const noexcept {
  EmitterStats s = stats_;
  s.status_received = link_.stats().status_received;
  s.link_bad_frames = link_.stats().bad_frames;
  s.encoder_configured = link_.encoder_configured();
  if (link_.has_status()) {
    s.encoder_frames_sent = link_.status().frames_sent;
    s.encoder_bad_packets = link_.status().bad_packets;
    s.encoder_rejected = link_.status().rejected;
    s.encoder_state = link_.status().state;
  }
  return s;
}

}  // namespace deckhand
