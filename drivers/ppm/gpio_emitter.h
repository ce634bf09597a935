#pragma once
// Bit-bangs PPM on a GPIO line for PREEMPT_RT boards without the encoder. Each edge: sleep
// (clock_nanosleep, TIMER_ABSTIME) until `spin` before it, busy-wait on CLOCK_MONOTONIC to the
// edge, set the line, and record completion − intended time into edge_error. On a stock kernel
// expect 50–250 µs of jitter (5–25 % of stick travel): that is why the encoder exists; the
// histogram says what this board achieves (docs/performance.md). emit() occupies the PPM thread
// for the frame's pulses (~10–20 ms); it never allocates. Thread-bound (see ppm_emitter.h).
#include <memory>

#include "drivers/ppm/gpio_line.h"
#include "drivers/ppm/ppm_emitter.h"
#include "rc/ppm_timeline.h"

namespace deckhand {

class GpioEmitter final : public PpmEmitter {
 public:
  GpioEmitter(std::unique_ptr<GpioLine> line, const PpmTiming& timing,
              std::int64_t spin_ns) noexcept;

  int emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept override;
  std::int64_t frame_period_ns() const noexcept override { return timing_.period_ns; }
  std::int64_t lead_ns() const noexcept override { return spin_ns_ + 200'000; }
  const char* name() const noexcept override { return "gpio"; }
  EmitterStats stats() const noexcept override { return stats_; }

 private:
  std::unique_ptr<GpioLine> line_;
  PpmTiming timing_;
  std::int64_t spin_ns_;
  PpmFrameEdges edges_;
  EmitterStats stats_;
};

}  // namespace deckhand
