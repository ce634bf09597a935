#include "drivers/ppm/gpio_emitter.h"

#include <ctime>

#include "core/clock.h"

namespace deckhand {

namespace {

void sleep_until(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    // EINTR: sleep again towards the same absolute deadline.
  }
}

}  // namespace

GpioEmitter::GpioEmitter(std::unique_ptr<GpioLine> line, const PpmTiming& timing,
                         std::int64_t spin_ns) noexcept
    : line_(std::move(line)), timing_(timing), spin_ns_(spin_ns) {}

int GpioEmitter::emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept {
  make_ppm_edges(frame, timing_, frame_start_ns, edges_);
  int rc = 0;
  for (int k = 0; k < edges_.count; ++k) {
    const PpmEdge& e = edges_.edges[static_cast<std::size_t>(k)];
    std::int64_t now = monotonic_ns();
    if (now > e.t_ns) {
      ++stats_.late_edges;
    } else {
      if (e.t_ns - now > spin_ns_) {
        sleep_until(e.t_ns - spin_ns_);
      }
      while ((now = monotonic_ns()) < e.t_ns) {
        // Busy-wait the last stretch: the sleep's wake-up latency is the error we avoid.
      }
    }
    const int r = line_->set(e.level);
    stats_.edge_error.add(monotonic_ns() - e.t_ns);
    if (r != 0) {
      ++stats_.errors;
      stats_.last_errno = -r;
      rc = r;
    }
  }
  if (rc == 0) {
    ++stats_.frames;
  }
  return rc;
}

}  // namespace deckhand
