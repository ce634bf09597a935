#pragma once
// The IMU thread's loop body: a serial IMU that survives unplugging and stalls.
//
// step() services the SerialLink (reopening the device by name when its back-off has run out),
// runs the driver's start-up dialogue after every (re)connection, and otherwise polls for
// samples. A device that stops sending for stall_timeout_ms while streaming is dropped and
// reconnected (a GX1 that lost continuous mode looks exactly like that). It never sleeps on its
// own: while disconnected it returns at once and wait_hint_ns() says when the next attempt is
// due, so the owning thread keeps its schedule. The start-up dialogue blocks for at most
// (retries × reply timeout) per command, which is acceptable only because no samples flow then.
//
// Thread model: thread-bound to the IMU thread.
#include <cstdint>
#include <memory>

#include "drivers/imu/imu_driver.h"
#include "drivers/serial/serial_link.h"

namespace deckhand::imu {

enum class ReaderState : std::uint8_t { kDisconnected, kStreaming };

struct ReaderStats {
  std::uint64_t connections = 0;
  std::uint64_t startup_failures = 0;
  std::uint64_t disconnects = 0;
  std::uint64_t stalls = 0;
  StartupReport last_startup;
};

class ImuReader {
 public:
  ImuReader(const ImuConfig& config, std::unique_ptr<ImuDriver> driver);

  std::size_t step(std::int64_t now_ns, int timeout_ms, ImuDriver::SampleBuffer& out) noexcept;
  ReaderState state() const noexcept { return state_; }
  // When disconnected: the time of the next open attempt.
  std::int64_t wait_hint_ns() const noexcept { return link_.next_attempt_ns(); }
  const ReaderStats& stats() const noexcept { return stats_; }
  const serial::LinkStats& link_stats() const noexcept { return link_.stats(); }
  ImuDriver& driver() noexcept { return *driver_; }

 private:
  ImuConfig config_;
  std::unique_ptr<ImuDriver> driver_;
  serial::SerialLink link_;
  ReaderState state_ = ReaderState::kDisconnected;
  std::uint64_t started_generation_ = 0;
  std::int64_t last_sample_ns_ = 0;
  ReaderStats stats_;
};

}  // namespace deckhand::imu
