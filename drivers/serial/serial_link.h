#pragma once
// A serial port that survives unplugging: a small state machine the owning thread drives.
//
//   kClosed ──service()──▶ open attempt ──ok──▶ kConnected ──read/write: disconnected──▶ kWaiting
//                               │ fail                                                     │
//                               └──────────────▶ kWaiting ◀── back-off ×2 (capped) ───────┘
//
// service(now_ns) makes at most one open attempt, and only when the back-off has run out; it
// never sleeps, so the owning loop keeps its own rhythm (a pinned real-time thread included).
// Open the device by a stable name (/dev/serial/by-id/...) so a re-plugged adapter that comes
// back as another ttyUSBn is found again. After every (re)connection `generation()` increments:
// the owner re-runs its device start-up dialogue when it changes.
//
// Thread model: thread-bound to the owning thread. The path is copied once at construction;
// nothing allocates afterwards.
#include <cstdint>
#include <span>
#include <string>

#include "drivers/serial/serial_port.h"

namespace deckhand::serial {

struct BackoffPolicy {
  std::int64_t initial_ns = 100'000'000;  // first retry after 100 ms ...
  std::int64_t max_ns = 5'000'000'000;    // ... doubling up to 5 s
};

enum class LinkState : std::uint8_t { kClosed, kConnected, kWaiting };
const char* to_string(LinkState s) noexcept;

struct LinkStats {
  std::uint64_t open_attempts = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t disconnects = 0;
  std::uint64_t connections = 0;
  SerialStatus last_error = SerialStatus::kOk;
  int last_errno = 0;
};

class SerialLink {
 public:
  SerialLink(std::string path, SerialSettings settings, BackoffPolicy backoff = {});
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  // Opens the port if it is closed and the back-off has elapsed. Returns the state afterwards.
  LinkState service(std::int64_t now_ns) noexcept;
  // Reads/writes when connected; a disconnect closes the port and schedules a retry at
  // now_ns + initial back-off. kNotOpen when not connected.
  IoResult read(std::span<std::uint8_t> buf, int timeout_ms, std::int64_t now_ns) noexcept;
  IoResult write(std::span<const std::uint8_t> data, int timeout_ms, std::int64_t now_ns) noexcept;
  // Drops the connection on the owner's initiative (e.g. the device stopped answering).
  void drop(std::int64_t now_ns) noexcept;

  LinkState state() const noexcept { return state_; }
  bool connected() const noexcept { return state_ == LinkState::kConnected; }
  std::uint64_t generation() const noexcept { return stats_.connections; }
  std::int64_t next_attempt_ns() const noexcept { return next_attempt_ns_; }
  std::int64_t current_backoff_ns() const noexcept { return backoff_ns_; }
  const LinkStats& stats() const noexcept { return stats_; }
  SerialPort& port() noexcept { return port_; }
  const std::string& path() const noexcept { return path_; }

 private:
  void lost(std::int64_t now_ns) noexcept;
  std::string path_;
  SerialSettings settings_;
  BackoffPolicy policy_;
  SerialPort port_;
  LinkState state_ = LinkState::kClosed;
  std::int64_t next_attempt_ns_ = 0;
  std::int64_t backoff_ns_;
  LinkStats stats_;
};

}  // namespace deckhand::serial
