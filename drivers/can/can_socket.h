#pragma once
// A raw SocketCAN socket: non-blocking, kernel-side filters, error frames enabled.
//
// Error frames (CAN_ERR_FLAG) never reach the caller as data: they are classified and counted
// (bus-off, error-passive/warning, lost arbitration, protocol violations, no ACK, controller
// restarted), and bus-off also comes back as a status so the owner can back off and retry. A
// send on a bus that is off or an interface that is down (ENETDOWN) or a full queue (ENOBUFS)
// is reported, never waited for past the caller's timeout.
//
// Thread model: thread-bound to the CAN thread. Not copyable (owns a descriptor); movable.
#include <cstdint>
#include <span>
#include <string>

#include "dronecan/can_frame.h"

namespace deckhand::can {

using dronecan::CanFrame;

enum class CanStatus : std::uint8_t {
  kOk,
  kTimeout,
  kNoInterface,  // open(): no such interface
  kNotCan,       // the kernel has no CAN (no can.ko / can-raw.ko)
  kNetworkDown,  // ENETDOWN: interface down or controller bus-off
  kBufferFull,   // ENOBUFS: the TX queue is full
  kBusOff,       // an error frame reported bus-off
  kNotOpen,
  kIoError,
};
const char* to_string(CanStatus s) noexcept;

struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;  // bits that must match; CAN_EFF_FLAG is added for extended filters
  bool extended = true;
};

struct CanErrorStats {
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off = 0;
  std::uint64_t controller = 0;  // error warning / passive, overflows
  std::uint64_t protocol = 0;    // bit, stuff, form errors
  std::uint64_t no_ack = 0;
  std::uint64_t lost_arbitration = 0;
  std::uint64_t restarted = 0;
  std::uint64_t tx_dropped = 0;  // sends that failed (ENOBUFS/ENETDOWN/timeout)
};

class CanSocket {
 public:
  CanSocket() noexcept = default;
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  CanSocket(CanSocket&& o) noexcept;
  CanSocket& operator=(CanSocket&& o) noexcept;
  ~CanSocket() { close(); }

  // Filters: empty = receive everything. Error frames are always subscribed.
  CanStatus open(const char* iface, std::span<const CanFilter> filters = {}) noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int errno_value() const noexcept { return errno_; }

  // Waits up to timeout_ms for a data frame; error frames are consumed and counted on the way
  // (kBusOff is returned when one says bus-off). Sets frame.t_ns to CLOCK_MONOTONIC.
  CanStatus receive(CanFrame& frame, int timeout_ms) noexcept;
  CanStatus send(const CanFrame& frame, int timeout_ms) noexcept;
  const CanErrorStats& error_stats() const noexcept { return errors_; }
  int fd() const noexcept { return fd_; }

 private:
  void classify_error(std::uint32_t can_id, const std::uint8_t* data) noexcept;
  int fd_ = -1;
  int errno_ = 0;
  CanErrorStats errors_;
};

}  // namespace deckhand::can
