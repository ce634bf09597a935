#include "drivers/ppm/ppm_sender.h"

#include "core/alloc_counter.h"
#include "core/clock.h"

namespace deckhand {

PpmSender::PpmSender(std::unique_ptr<PpmEmitter> emitter, const PpmConfig& config,
                     std::int64_t command_timeout_ns)
    : emitter_(std::move(emitter)),
      mapper_(config),
      hold_failsafe_(config.failsafe_mode == PpmFailsafeMode::kHold),
      command_timeout_ns_(command_timeout_ns) {}

PpmSender::~PpmSender() {
  stop();
}

void PpmSender::step(std::int64_t frame_start_ns, std::int64_t now_ns) noexcept {
  ++stats_.frames;
  commands_.refresh();
  const TimedStickCommand& cmd = commands_.latest();
  const bool fresh = cmd.valid && now_ns - cmd.t_ns <= command_timeout_ns_;
  int rc = 0;
  if (fresh) {
    mapper_.map(cmd.command, frame_);
    rc = emitter_->emit(frame_, frame_start_ns);
  } else {
    ++stats_.stale_frames;
    if (hold_failsafe_) {
      rc = emitter_->emit(mapper_.failsafe_frame(), frame_start_ns);
    }
  }
  if (rc != 0) {
    ++stats_.emit_errors;
  }
  emitter_->poll();
}

void PpmSender::start(const ThreadSpec& spec) {
  stop_.store(false, std::memory_order_relaxed);
  thread_ = RtThread(spec, [this] { run(); });
}

void PpmSender::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) {
    thread_.join();
  }
}

void PpmSender::run() noexcept {
  const std::int64_t period = emitter_->frame_period_ns();
  const std::int64_t lead = emitter_->lead_ns();
  PeriodicLoop loop(period, monotonic_ns() + period);
  // The first frame may fault in pages and set up the emitter's buffers; count from the second.
  step(loop.wait() + lead, monotonic_ns());
  const AllocationScope scope;
  std::uint64_t n = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    const std::int64_t deadline = loop.wait();
    step(deadline + lead, monotonic_ns());
    if (++n % 8 == 0 || stop_.load(std::memory_order_relaxed)) {
      PpmSenderStats& out = published_.writable();
      out = stats_;
      out.emitter = emitter_->stats();
      out.mapper = mapper_.stats();
      out.loop = loop.stats();
      out.allocations = scope.allocations();
      published_.publish_written();
    }
  }
}

}  // namespace deckhand
