#include "pipeline/heartbeat.h"

#include <stdexcept>

#include "core/clock.h"

namespace deckhand {

HeartbeatBoard::Slot HeartbeatBoard::add(std::string name, std::int64_t allowance_ns) {
  if (count_ == kMaxThreads) {
    throw std::length_error("HeartbeatBoard: too many threads");
  }
  Entry& e = slots_[count_];
  e.name = std::move(name);
  e.allowance_ns = allowance_ns;
  e.registered_ns = monotonic_ns();
  e.last_ns.store(e.registered_ns, std::memory_order_relaxed);
  return count_++;
}

int HeartbeatBoard::first_stale(std::int64_t now_ns) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    const Entry& e = slots_[i];
    if (now_ns - e.last_ns.load(std::memory_order_relaxed) > e.allowance_ns) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace deckhand
