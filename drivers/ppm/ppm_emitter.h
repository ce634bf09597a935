#pragma once
// One interface for every way the daemon drives the transmitter's trainer port: the AVR PPM
// encoder (serial protocol), SBUS on a UART, direct GPIO bit-banging, a timeline file. The
// board picks the backend by config ([ppm].emitter, make_emitter()), not by #ifdef.
//
// Thread-bound to the PPM thread: emit() and poll() are called from it at the emitter's frame
// period and never allocate or take a lock; stats() is a copy for the same thread, which
// publishes it to other threads (PpmSender does, through a Mailbox).
#include <cstdint>

#include "core/latency_histogram.h"
#include "rc/channel_frame.h"

namespace deckhand {

struct EmitterStats {
  std::uint64_t frames = 0;        // frames handed to the device completely
  std::uint64_t errors = 0;        // write / ioctl failures
  std::uint64_t short_writes = 0;  // the device took only part of a frame (buffer full)
  int last_errno = 0;
  // Encoder link
  std::uint64_t status_received = 0;
  std::uint64_t link_bad_frames = 0;
  std::uint32_t encoder_frames_sent = 0;  // as the encoder reports them
  std::uint16_t encoder_bad_packets = 0;
  std::uint16_t encoder_rejected = 0;
  std::uint8_t encoder_state = 0;
  bool encoder_configured = false;
  // GPIO: actual minus intended time of each edge (the ioctl's completion), and edges that
  // were already late when the emitter got to them.
  LatencyHistogram edge_error;
  std::uint64_t late_edges = 0;
};

class PpmEmitter {
 public:
  virtual ~PpmEmitter() = default;
  // Sends one frame whose first edge is due at `frame_start_ns` (CLOCK_MONOTONIC; the file
  // emitter writes it as given). Returns 0 or -errno. The GPIO emitter returns after the
  // frame's last edge; the others return once the bytes are queued.
  virtual int emit(const ChannelFrame& frame, std::int64_t frame_start_ns) noexcept = 0;
  // Called between frames: reads what the device sent back (encoder STATUS).
  virtual void poll() noexcept {}
  // The rate at which emit() is called.
  virtual std::int64_t frame_period_ns() const noexcept = 0;
  // How long before a frame's start emit() must be called (GPIO: the wake-up margin).
  virtual std::int64_t lead_ns() const noexcept { return 0; }
  virtual const char* name() const noexcept = 0;
  virtual EmitterStats stats() const noexcept = 0;
};

}  // namespace deckhand
