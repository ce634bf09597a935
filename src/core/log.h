#pragma once
// Non-blocking logging for real-time threads.
//
// A real-time thread never formats text or touches a file descriptor: it pushes a fixed-size
// LogRecord (level, time, a static format string, up to four numeric or static-string
// arguments) into its own SPSC ring (LogChannel) and moves on. One normal-priority thread
// (LogDrain) formats the records to stderr — with journald's "<N>" priority prefixes when
// running under systemd — rate-limits each message, and counts what was dropped because a ring
// was full or a message was rate-limited.
//
// Format strings use "{}" placeholders and must be string literals (their address is the
// message id). Thread model: a LogChannel is thread-bound to the one thread that writes it;
// LogDrain is thread-safe to construct channels from the set-up thread, then thread-bound to
// its drain thread. Threads without a channel (start-up, tools) log synchronously through
// log_now(), which may block and is forbidden on the real-time path.
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "core/clock.h"
#include "core/spsc_ring.h"

namespace deckhand {

enum class LogLevel : std::uint8_t { kError = 3, kWarning = 4, kNotice = 5, kInfo = 6, kDebug = 7 };

struct LogArg {
  enum class Kind : std::uint8_t { kNone, kInt, kUint, kDouble, kStr };
  Kind kind = Kind::kNone;
  union {
    std::int64_t i;
    std::uint64_t u;
    double d;
    const char* s;  // must point to static storage
  };
  LogArg() : i(0) {}
  template <typename T>
  static LogArg from(T v) {
    LogArg a;
    if constexpr (std::is_same_v<T, bool>) {
      a.kind = Kind::kStr;
      a.s = v ? "true" : "false";
    } else if constexpr (std::is_floating_point_v<T>) {
      a.kind = Kind::kDouble;
      a.d = static_cast<double>(v);
    } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
      a.kind = Kind::kInt;
      a.i = static_cast<std::int64_t>(v);
    } else if constexpr (std::is_integral_v<T> || std::is_enum_v<T>) {
      a.kind = Kind::kUint;
      a.u = static_cast<std::uint64_t>(v);
    } else {
      static_assert(std::is_convertible_v<T, const char*>, "log arguments: numbers or literals");
      a.kind = Kind::kStr;
      a.s = v;
    }
    return a;
  }
};

struct LogRecord {
  std::int64_t t_ns = 0;
  const char* format = nullptr;
  LogLevel level = LogLevel::kInfo;
  std::uint8_t nargs = 0;
  std::array<LogArg, 4> args{};
};

// Formats a record as text (no prefix, no newline). Reentrant.
std::string format_record(const LogRecord& r);

class LogChannel {
 public:
  static constexpr std::size_t kCapacity = 256;
  explicit LogChannel(std::string thread_name) : name_(std::move(thread_name)) {}

  template <typename... Args>
  void log(LogLevel level, const char* format, Args... args) noexcept {
    static_assert(sizeof...(Args) <= 4, "at most four log arguments");
    LogRecord r;
    r.t_ns = monotonic_ns();
    r.format = format;
    r.level = level;
    r.nargs = static_cast<std::uint8_t>(sizeof...(Args));
    std::size_t i = 0;
    ((r.args[i++] = LogArg::from(args)), ...);
    if (!ring_.try_push(r)) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  const std::string& name() const noexcept { return name_; }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  friend class LogDrain;
  std::string name_;
  SpscRing<LogRecord, kCapacity> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

struct LogDrainOptions {
  bool journald_prefix = false;  // "<N>" prefixes (set when $JOURNAL_STREAM is present)
  int burst = 20;                // messages per format string allowed in a burst ...
  double per_second = 5.0;       // ... refilled at this rate
  LogLevel max_level = LogLevel::kInfo;
};

class LogDrain {
 public:
  explicit LogDrain(LogDrainOptions options, std::FILE* out = stderr);
  // Set-up time only: a channel for one real-time thread. The drain owns it.
  LogChannel& make_channel(const std::string& thread_name);
  // Drains every channel once; returns the number of records written. Call from the drain
  // thread (or periodically from a non-real-time loop).
  std::size_t drain();
  std::uint64_t dropped_full() const;  // ring full, summed over channels
  std::uint64_t dropped_rate_limited() const noexcept { return rate_limited_; }
  std::uint64_t written() const noexcept { return written_; }

 private:
  struct Bucket {
    const char* format;
    double tokens;
    std::int64_t last_ns;
    std::uint64_t suppressed;
  };
  bool admit(const LogRecord& r);
  void write(const LogChannel& ch, const LogRecord& r);

  LogDrainOptions options_;
  std::FILE* out_;
  mutable std::mutex channels_mutex_;  // guards the channel list against set-up racing drain
  std::vector<std::unique_ptr<LogChannel>> channels_;
  std::vector<Bucket> buckets_;
  std::uint64_t rate_limited_ = 0;
  std::uint64_t written_ = 0;
};

// Synchronous logging for non-real-time code (start-up, tools). Honours the journald prefix
// when $JOURNAL_STREAM is set.
void log_now(LogLevel level, const std::string& text);
bool running_under_journald();

}  // namespace deckhand
