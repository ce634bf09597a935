#pragma once
// The PPM thread: at the emitter's frame period it takes the newest stick command from a
// Mailbox, maps it to channels and hands the frame to the emitter. A command older than the
// command timeout (the control loop stalled or died) is not repeated: in failsafe "hold" mode
// the failsafe frame is sent, in "stop" mode nothing is (the encoder's watchdog then stops the
// train, the GPIO line stays idle) — the transmitter gets control back either way.
//
// Thread model: start()/stop() from the owning (set-up) thread; commands() is written by one
// control thread; published() is read by one telemetry thread; step() is for tests and the
// simulator when no thread runs. After the first frame the thread never allocates, locks or
// blocks outside the emitter's own device write (it counts its allocations to prove it).
#include <atomic>
#include <cstdint>
#include <memory>

#include "config/ppm_config.h"
#include "core/mailbox.h"
#include "core/periodic_loop.h"
#include "core/rt_thread.h"
#include "drivers/ppm/ppm_emitter.h"
#include "rc/stick_mapper.h"

namespace deckhand {

struct TimedStickCommand {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC time the controller produced it
  bool valid = false;
  TransmitterInputs command;
};

struct PpmSenderStats {
  std::uint64_t frames = 0;        // cycles run
  std::uint64_t stale_frames = 0;  // cycles without a fresh command
  std::uint64_t emit_errors = 0;
  std::uint64_t allocations = 0;  // heap allocations on the PPM thread after its first frame
  EmitterStats emitter;
  MapperStats mapper;
  LoopStats loop;
};

class PpmSender {
 public:
  PpmSender(std::unique_ptr<PpmEmitter> emitter, const PpmConfig& config,
            std::int64_t command_timeout_ns);
  PpmSender(const PpmSender&) = delete;
  PpmSender& operator=(const PpmSender&) = delete;
  ~PpmSender();

  Mailbox<TimedStickCommand>& commands() noexcept { return commands_; }
  Mailbox<PpmSenderStats>& published() noexcept { return published_; }

  // One frame starting at `frame_start_ns`, judged fresh or stale against `now_ns`.
  void step(std::int64_t frame_start_ns, std::int64_t now_ns) noexcept;
  const PpmSenderStats& stats() const noexcept { return stats_; }
  PpmEmitter& emitter() noexcept { return *emitter_; }

  void start(const ThreadSpec& spec);
  void stop();

 private:
  void run() noexcept;

  std::unique_ptr<PpmEmitter> emitter_;
  StickMapper mapper_;
  bool hold_failsafe_;
  std::int64_t command_timeout_ns_;
  Mailbox<TimedStickCommand> commands_;
  Mailbox<PpmSenderStats> published_;
  PpmSenderStats stats_;
  ChannelFrame frame_;
  std::atomic<bool> stop_{false};
  RtThread thread_;
};

}  // namespace deckhand
