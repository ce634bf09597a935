#pragma once
// Liveness of the real-time threads, for the systemd watchdog: each thread beats its own slot
// (one relaxed store, no lock); the supervisor pings WATCHDOG=1 only when every registered
// thread has beaten within its allowance, so a hung thread makes systemd restart the daemon
// (after the PPM emitter's own failsafe has already acted).
//
// Thread model: set-up (add) on one thread before the others start; beat() is thread-safe
// (one writer per slot); stale() is called by the supervisor.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "core/cacheline.h"

namespace deckhand {

class HeartbeatBoard {
 public:
  static constexpr std::size_t kMaxThreads = 16;
  using Slot = std::size_t;

  // Registers a thread that must beat at least every `allowance_ns`.
  Slot add(std::string name, std::int64_t allowance_ns);
  void beat(Slot slot, std::int64_t now_ns) noexcept {
    slots_[slot].last_ns.store(now_ns, std::memory_order_relaxed);
  }
  // Index of the first thread whose last beat is older than its allowance (never-beaten
  // counts as stale once `now` is past its allowance from registration), or -1 if all fresh.
  int first_stale(std::int64_t now_ns) const noexcept;
  const std::string& name(Slot slot) const { return slots_[slot].name; }
  std::size_t size() const noexcept { return count_; }

 private:
  struct alignas(kCacheLine) Entry {
    std::atomic<std::int64_t> last_ns{0};
    std::int64_t allowance_ns = 0;
    std::int64_t registered_ns = 0;
    std::string name;
  };
  std::array<Entry, kMaxThreads> slots_{};
  std::size_t count_ = 0;
};

}  // namespace deckhand
