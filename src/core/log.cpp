#include "core/log.h"

#include <algorithm>
#include <cinttypes>
#include <cstdlib>
#include <cstring>

namespace deckhand {

namespace {

void append_arg(std::string& out, const LogArg& a) {
  char buf[64];
  switch (a.kind) {
    case LogArg::Kind::kInt:
      std::snprintf(buf, sizeof buf, "%" PRId64, a.i);
      out += buf;
      break;
    case LogArg::Kind::kUint:
      std::snprintf(buf, sizeof buf, "%" PRIu64, a.u);
      out += buf;
      break;
    case LogArg::Kind::kDouble:
      std::snprintf(buf, sizeof buf, "%.6g", a.d);
      out += buf;
      break;
    case LogArg::Kind::kStr: out += a.s != nullptr ? a.s : "(null)"; break;
    case LogArg::Kind::kNone: break;
  }
}

const char* level_name(LogLevel l) {
  switch (l) {
    case LogLevel::kError: return "error";
    case LogLevel::kWarning: return "warning";
    case LogLevel::kNotice: return "notice";
    case LogLevel::kInfo: return "info";
    case LogLevel::kDebug: return "debug";
  }
  return "?";
}

}  // namespace

std::string format_record(const LogRecord& r) {
  std::string out;
  std::size_t next = 0;
  for (const char* p = r.format; p != nullptr && *p != '\0'; ++p) {
    if (p[0] == '{' && p[1] == '}') {
      if (next < r.nargs) {
        append_arg(out, r.args[next]);
      }
      ++next;
      ++p;
    } else {
      out += *p;
    }
  }
  return out;
}

bool running_under_journald() {
  return std::getenv("JOURNAL_STREAM") != nullptr;
}

void log_now(LogLevel level, const std::string& text) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  if (running_under_journald()) {
    std::fprintf(stderr, "<%d>%s\n", static_cast<int>(level), text.c_str());
  } else {
    std::fprintf(stderr, "deckhand: %s: %s\n", level_name(level), text.c_str());
  }
}

LogDrain::LogDrain(LogDrainOptions options, std::FILE* out) : options_(options), out_(out) {}

LogChannel& LogDrain::make_channel(const std::string& thread_name) {
  std::lock_guard lock(channels_mutex_);
  channels_.push_back(std::make_unique<LogChannel>(thread_name));
  return *channels_.back();
}

std::uint64_t LogDrain::dropped_full() const {
  std::lock_guard lock(channels_mutex_);
  std::uint64_t n = 0;
  for (const auto& ch : channels_) {
    n += ch->dropped();
  }
  return n;
}

bool LogDrain::admit(const LogRecord& r) {
  Bucket* b = nullptr;
  for (auto& candidate : buckets_) {
    if (candidate.format == r.format) {
      b = &candidate;
      break;
    }
  }
  if (b == nullptr) {
    buckets_.push_back({r.format, static_cast<double>(options_.burst), r.t_ns, 0});
    b = &buckets_.back();
  }
  const double elapsed_s = static_cast<double>(r.t_ns - b->last_ns) / 1e9;
  b->last_ns = r.t_ns;
  if (elapsed_s > 0) {
    b->tokens =
        std::min(static_cast<double>(options_.burst), b->tokens + elapsed_s * options_.per_second);
  }
  if (b->tokens >= 1.0) {
    b->tokens -= 1.0;
    return true;
  }
  ++b->suppressed;
  ++rate_limited_;
  return false;
}

void LogDrain::write(const LogChannel& ch, const LogRecord& r) {
  const std::string text = format_record(r);
  const double t_s = static_cast<double>(r.t_ns) / 1e9;
  if (options_.journald_prefix) {
    std::fprintf(out_, "<%d>[%s] %s\n", static_cast<int>(r.level), ch.name().c_str(), text.c_str());
  } else {
    std::fprintf(out_, "%.6f %s [%s] %s\n", t_s, level_name(r.level), ch.name().c_str(),
                 text.c_str());
  }
  ++written_;
}

std::size_t LogDrain::drain() {
  std::lock_guard lock(channels_mutex_);
  std::size_t n = 0;
  for (auto& ch : channels_) {
    while (LogRecord* r = ch->ring_.front()) {
      if (r->level <= options_.max_level && admit(*r)) {
        write(*ch, *r);
        ++n;
      }
      ch->ring_.pop();
    }
  }
  if (n > 0) {
    std::fflush(out_);
  }
  return n;
}

}  // namespace deckhand
