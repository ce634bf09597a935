#pragma once
// A serial IMU: the start-up dialogue with the device, then streaming samples.
//
// start() runs the protocol's set-up (blocking, bounded by per-reply timeouts and retries; call
// it at start-up and after every reconnection, never from a loop with a deadline). poll() reads
// what the port has (waiting up to its timeout), parses it and returns timestamped samples:
// no allocation, no lock, nothing but the one poll()+read() on the port.
//
// Timestamps: each packet's arrival is the read's time minus the wire time of the bytes that
// came after it in the same read; DeviceClock maps the device ticks onto CLOCK_MONOTONIC with
// the packet's own wire time and the device latency as the fixed delay.
//
// Thread model: thread-bound to the IMU thread (or the CLI's main thread).
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "drivers/serial/serial_port.h"
#include "imu/device_clock.h"
#include "imu/imu_config.h"
#include "imu/imu_sample.h"

namespace deckhand::imu {

enum class ImuStatus : std::uint8_t {
  kOk,
  kNoReply,       // the device did not answer a set-up command (after the retries)
  kNack,          // it answered with an error code
  kBadReply,      // it answered something implausible (e.g. a zero gain scale)
  kDisconnected,  // the port went away
  kPortError,
};
const char* to_string(ImuStatus s) noexcept;

struct StartupReport {
  ImuStatus status = ImuStatus::kOk;
  const char* failed_step = "";  // static string: which command did not work
  int nack_code = 0;
  // What the device told us.
  double accel_gain_scale = 0;  // GX1
  double gyro_gain_scale = 0;
  double mag_gain_scale = 0;
  std::uint16_t base_rate_hz = 0;  // MIP
  std::uint16_t decimation = 0;
};

struct ImuStats {
  std::uint64_t samples = 0;
  std::uint64_t rejected_packets = 0;  // good framing but not a usable sample
  std::uint64_t bytes = 0;
  std::uint64_t skipped_bytes = 0;
  std::uint64_t bad_checksum = 0;
  std::uint64_t bad_layout = 0;
  std::uint64_t clock_restarts = 0;
};

class ImuDriver {
 public:
  static constexpr std::size_t kReadBytes = 256;
  static constexpr std::size_t kMaxSamplesPerPoll = 32;  // ≥ kReadBytes / shortest packet + 1
  using SampleBuffer = std::array<ImuSample, kMaxSamplesPerPoll>;

  virtual ~ImuDriver() = default;
  virtual StartupReport start(serial::SerialPort& port) = 0;
  // Samples decoded from one read; `io` says how the read went (timeout, disconnect...).
  virtual std::size_t poll(serial::SerialPort& port, int timeout_ms, SampleBuffer& out,
                           serial::IoResult& io) noexcept = 0;
  virtual ImuStats stats() const noexcept = 0;
};

// What a failed port read or write means for the IMU: unplugged, or some other port error.
inline ImuStatus status_of(const serial::IoResult& r) noexcept {
  return r.status == serial::SerialStatus::kDisconnected ? ImuStatus::kDisconnected
                                                         : ImuStatus::kPortError;
}

// The driver for config.protocol (kGx1 or kMip); nullptr for kNone.
std::unique_ptr<ImuDriver> make_imu_driver(const ImuConfig& config);

namespace detail {
// Arrival time of each packet's last byte, as an upper bound (what DeviceClock needs): a byte k
// positions before the end of a read arrived at least k character times before the read
// returned; and a packet cannot have arrived before the previous one plus its own wire time
// (this matters when a backlog spans several reads). Non-decreasing. Thread-bound.
class ArrivalEstimator {
 public:
  std::int64_t estimate(std::int64_t t_read_ns, std::size_t end, std::size_t n,
                        std::size_t packet_bytes, std::int64_t char_ns) noexcept {
    std::int64_t t = t_read_ns - static_cast<std::int64_t>(n - end) * char_ns;
    if (have_last_) {
      t = std::max(t, last_ns_ + static_cast<std::int64_t>(packet_bytes) * char_ns);
    }
    t = std::min(t, t_read_ns);
    last_ns_ = t;
    have_last_ = true;
    return t;
  }
  void reset() noexcept { have_last_ = false; }

 private:
  std::int64_t last_ns_ = 0;
  bool have_last_ = false;
};
}  // namespace detail

}  // namespace deckhand::imu
