#pragma once
// SBUS on a UART (100000 baud 8E2) for radios that take SBUS on the trainer port and for
// SBUS→PPM converters. SBUS is an inverted signal: a Linux UART's TX needs a hardware
// inverter (one transistor or a 74HC14 gate) unless the SoC UART can invert it (docs/ppm.md).
// One 25-byte frame per period (14 ms by default). Thread-bound (see ppm_emitter.h).
#include <memory>

#include "drivers/ppm/byte_stream.h"
#include "drivers/ppm/ppm_emitter.h"
#include "rc/sbus_codec.h"

namespace deckhand {

class SbusEmitter final : public PpmEmitter {
 public:
  SbusEmitter(std::unique_ptr<ByteStream> stream, std::int64_t period_ns) noexcept;

  int emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept override;
  std::int64_t frame_period_ns() const noexcept override { return period_ns_; }
  const char* name() const noexcept override { return "sbus"; }
  EmitterStats stats() const noexcept override { return stats_; }

 private:
  std::unique_ptr<ByteStream> stream_;
  std::int64_t period_ns_;
  SbusFrame frame_{};
  EmitterStats stats_;
};

}  // namespace deckhand
