#pragma once
// Reconnect schedule after an unplug: the first attempt `min` after the loss, then the delay
// doubles up to `max`, so a camera that comes back at once is found quickly and one that stays
// away costs one failed open() every `max`. Reentrant value type; times in CLOCK_MONOTONIC ns.
#include <algorithm>
#include <cstdint>

namespace deckhand::camera {

class Backoff {
 public:
  Backoff(std::int64_t min_ns, std::int64_t max_ns) noexcept
      : min_ns_(std::max<std::int64_t>(min_ns, 0)),
        max_ns_(std::max(max_ns, std::max<std::int64_t>(min_ns, 0))),
        delay_ns_(min_ns_) {}

  // The device was lost (or an attempt failed) at `now_ns`: schedules the next attempt.
  void schedule(std::int64_t now_ns) noexcept {
    next_ns_ = now_ns + delay_ns_;
    delay_ns_ = std::min(max_ns_, delay_ns_ > max_ns_ / 2 ? max_ns_ : delay_ns_ * 2);
  }
  bool due(std::int64_t now_ns) const noexcept { return now_ns >= next_ns_; }
  std::int64_t next_attempt_ns() const noexcept { return next_ns_; }
  // Delay the next schedule() will use.
  std::int64_t delay_ns() const noexcept { return delay_ns_; }
  // Streaming again: the next loss starts from `min` again.
  void reset() noexcept {
    delay_ns_ = min_ns_;
    next_ns_ = 0;
  }

 private:
  std::int64_t min_ns_;
  std::int64_t max_ns_;
  std::int64_t delay_ns_;
  std::int64_t next_ns_ = 0;
};

}  // namespace deckhand::camera
