#include "drivers/imu/imu_reader.h"

#include <utility>

namespace deckhand::imu {
namespace {

serial::SerialSettings settings_for(const ImuConfig& c) {
  serial::SerialSettings s;
  s.baud = c.baud;
  return s;
}

serial::BackoffPolicy backoff_for(const ImuConfig& c) {
  return {static_cast<std::int64_t>(c.reconnect_initial_ms * 1e6),
          static_cast<std::int64_t>(c.reconnect_max_ms * 1e6)};
}

}  // namespace

ImuReader::ImuReader(const ImuConfig& config, std::unique_ptr<ImuDriver> driver)
    : config_(config),
      driver_(std::move(driver)),
      link_(config.device, settings_for(config), backoff_for(config)) {}

std::size_t ImuReader::step(std::int64_t now_ns, int timeout_ms,
                            ImuDriver::SampleBuffer& out) noexcept {
  if (link_.service(now_ns) != serial::LinkState::kConnected) {
    state_ = ReaderState::kDisconnected;
    return 0;
  }
  if (started_generation_ != link_.generation()) {
    ++stats_.connections;
    stats_.last_startup = driver_->start(link_.port());
    if (stats_.last_startup.status != ImuStatus::kOk) {
      ++stats_.startup_failures;
      link_.drop(now_ns);
      state_ = ReaderState::kDisconnected;
      return 0;
    }
    started_generation_ = link_.generation();
    last_sample_ns_ = now_ns;
    state_ = ReaderState::kStreaming;
  }
  serial::IoResult io;
  const std::size_t n = driver_->poll(link_.port(), timeout_ms, out, io);
  if (io.status == serial::SerialStatus::kDisconnected ||
      io.status == serial::SerialStatus::kIoError) {
    ++stats_.disconnects;
    link_.drop(now_ns);
    state_ = ReaderState::kDisconnected;
    return n;
  }
  if (n > 0) {
    last_sample_ns_ = out[n - 1].t_arrival_ns;
  } else if (now_ns - last_sample_ns_ > static_cast<std::int64_t>(config_.stall_timeout_ms * 1e6)) {
    ++stats_.stalls;
    link_.drop(now_ns);
    state_ = ReaderState::kDisconnected;
  }
  return n;
}

}  // namespace deckhand::imu
