#pragma once
// Outcomes of serial-port operations, as values (kernel-facing code never throws).
// Value types; reentrant.
#include <cstddef>
#include <cstdint>

namespace deckhand::serial {

enum class SerialStatus : std::uint8_t {
  kOk,
  kTimeout,          // nothing (or not everything) moved before the deadline
  kDisconnected,     // hang-up, EIO or ENXIO: the device went away (USB unplug, pty master closed)
  kNotOpen,          // operation on a closed port
  kNoDevice,         // open(): path does not exist (yet)
  kBusy,             // open(): another process holds the port (flock / TIOCEXCL)
  kPermission,       // open(): EACCES / EPERM
  kNotATty,          // open(): the path is not a terminal device
  kUnsupportedBaud,  // the driver refused the rate, or read back a different one
  kBadSettings,      // data bits / stop bits out of range
  kIoError,          // anything else; sys_errno says what
};

const char* to_string(SerialStatus s) noexcept;

// Result of a read or write: how many bytes moved and why it stopped.
struct IoResult {
  SerialStatus status = SerialStatus::kOk;
  std::size_t bytes = 0;
  int sys_errno = 0;
  bool ok() const noexcept { return status == SerialStatus::kOk; }
};

}  // namespace deckhand::serial
