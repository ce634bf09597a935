#pragma once
// Drives the AVR PPM encoder (firmware/ppm-encoder) over a serial port: CONFIG until the
// encoder reports it runs our configuration (it forgets it on reset, and a Nano resets when
// the port opens), then one CHANNELS packet per frame; STATUS replies are read in poll().
// The encoder's own watchdog takes over when packets stop (failsafe values or train stopped).
// After the stream reconnects (USB unplugged and back) the encoder has reset: what it said
// before is forgotten and CONFIG goes out at once.
// Thread-bound (see ppm_emitter.h).
#include <memory>

#include "drivers/ppm/byte_stream.h"
#include "drivers/ppm/ppm_emitter.h"
#include "rc/encoder_link.h"

namespace deckhand {

class EncoderEmitter final : public PpmEmitter {
 public:
  // Re-sends CONFIG every this many frames while the encoder has not confirmed it.
  static constexpr int kConfigRetryFrames = 10;

  EncoderEmitter(std::unique_ptr<ByteStream> stream, const ppmlink_config& config) noexcept;

  int emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept override;
  void poll() noexcept override;
  std::int64_t frame_period_ns() const noexcept override;
  const char* name() const noexcept override { return "encoder"; }
  EmitterStats stats() const noexcept override;
  const EncoderLink& link() const noexcept { return link_; }

 private:
  int send(std::size_t len) noexcept;

  std::unique_ptr<ByteStream> stream_;
  EncoderLink link_;
  EncoderLink::Packet packet_{};
  std::array<std::uint8_t, 256> rx_{};
  int frames_since_config_ = kConfigRetryFrames;
  std::uint64_t generation_ = 0;
  EmitterStats stats_;
};

}  // namespace deckhand
