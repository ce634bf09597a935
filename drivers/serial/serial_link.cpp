#include "drivers/serial/serial_link.h"

#include <algorithm>
#include <utility>

namespace deckhand::serial {

const char* to_string(LinkState s) noexcept {
  switch (s) {
    case LinkState::kClosed: return "closed";
    case LinkState::kConnected: return "connected";
    case LinkState::kWaiting: return "waiting";
  }
  return "?";
}

SerialLink::SerialLink(std::string path, SerialSettings settings, BackoffPolicy backoff)
    : path_(std::move(path)),
      settings_(settings),
      policy_(backoff),
      backoff_ns_(backoff.initial_ns) {}

LinkState SerialLink::service(std::int64_t now_ns) noexcept {
  if (state_ == LinkState::kConnected) {
    return state_;
  }
  if (state_ == LinkState::kWaiting && now_ns < next_attempt_ns_) {
    return state_;
  }
  ++stats_.open_attempts;
  const SerialStatus s = port_.open(path_.c_str(), settings_);
  if (s == SerialStatus::kOk) {
    state_ = LinkState::kConnected;
    backoff_ns_ = policy_.initial_ns;
    ++stats_.connections;
    return state_;
  }
  ++stats_.open_failures;
  stats_.last_error = s;
  stats_.last_errno = port_.errno_value();
  state_ = LinkState::kWaiting;
  next_attempt_ns_ = now_ns + backoff_ns_;
  backoff_ns_ = std::min(backoff_ns_ * 2, policy_.max_ns);
  return state_;
}

void SerialLink::lost(std::int64_t now_ns) noexcept {
  port_.close();
  ++stats_.disconnects;
  state_ = LinkState::kWaiting;
  backoff_ns_ = policy_.initial_ns;
  next_attempt_ns_ = now_ns + backoff_ns_;
}

void SerialLink::drop(std::int64_t now_ns) noexcept {
  if (state_ == LinkState::kConnected) {
    lost(now_ns);
  }
}

IoResult SerialLink::read(std::span<std::uint8_t> buf, int timeout_ms,
                          std::int64_t now_ns) noexcept {
  if (state_ != LinkState::kConnected) {
    return {SerialStatus::kNotOpen, 0, 0};
  }
  IoResult r = port_.read(buf, timeout_ms);
  if (r.status == SerialStatus::kDisconnected || r.status == SerialStatus::kIoError) {
    stats_.last_error = r.status;
    stats_.last_errno = r.sys_errno;
    lost(now_ns);
  }
  return r;
}

IoResult SerialLink::write(std::span<const std::uint8_t> data, int timeout_ms,
                           std::int64_t now_ns) noexcept {
  if (state_ != LinkState::kConnected) {
    return {SerialStatus::kNotOpen, 0, 0};
  }
  IoResult r = port_.write(data, timeout_ms);
  if (r.status == SerialStatus::kDisconnected || r.status == SerialStatus::kIoError) {
    stats_.last_error = r.status;
    stats_.last_errno = r.sys_errno;
    lost(now_ns);
  }
  return r;
}

}  // namespace deckhand::serial
