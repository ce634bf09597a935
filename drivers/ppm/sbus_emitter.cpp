#include "drivers/ppm/sbus_emitter.h"

#include <cerrno>

namespace deckhand {

SbusEmitter::SbusEmitter(std::unique_ptr<ByteStream> stream, std::int64_t period_ns) noexcept
    : stream_(std::move(stream)), period_ns_(period_ns) {}

int SbusEmitter::emit(const ChannelFrame& frame, std::int64_t) noexcept {
  encode_sbus(frame, 0, frame_);
  const ssize_t n = stream_->write_some(frame_);
  if (n < 0) {
    ++stats_.errors;
    stats_.last_errno = static_cast<int>(-n);
    return static_cast<int>(n);
  }
  if (static_cast<std::size_t>(n) != frame_.size()) {
    // Receivers resynchronise on the inter-frame gap, so a cut frame costs one frame.
    ++stats_.short_writes;
    return -EAGAIN;
  }
  ++stats_.frames;
  return 0;
}

}  // namespace deckhand
