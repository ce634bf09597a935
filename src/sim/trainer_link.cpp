#include "sim/trainer_link.h"

#include <cmath>

#include "rc/stick_mapper.h"

namespace deckhand::sim {

TrainerLink::TrainerLink(const PpmConfig& ppm, const TrainerLinkParams& p) noexcept
    : ppm_(ppm),
      p_(p),
      latency_ns_(std::llround(p.latency_s * 1e9)),
      timeout_ns_(std::llround(p.signal_timeout_s * 1e9)) {}

void TrainerLink::push(const ChannelFrame& frame, std::int64_t t_ns) noexcept {
  Entry e;
  e.t_ns = t_ns;
  auto stick = [&](int f) {
    const int ch = ppm_.stick_channel[static_cast<std::size_t>(f)];
    const double us = ch < frame.count ? frame.width_ns[static_cast<std::size_t>(ch)] * 1e-3 : 0.0;
    return stick_from_width(ppm_, f, us);
  };
  e.sticks = StickCommand{stick(2), stick(0), stick(1), stick(3)}.clamped();
  if (count_ == kQueue) {
    head_ = (head_ + 1) % kQueue;
    --count_;
    ++dropped_;
  }
  queue_[(head_ + count_) % kQueue] = e;
  ++count_;
  ++frames_;
}

StickCommand TrainerLink::sticks_at(std::int64_t t_ns) noexcept {
  // Frames whose delay has passed become what the vehicle obeys, in order.
  while (count_ > 0 && queue_[head_].t_ns + latency_ns_ <= t_ns) {
    current_ = queue_[head_];
    have_current_ = true;
    head_ = (head_ + 1) % kQueue;
    --count_;
  }
  trainer_active_ = have_current_ && t_ns - latency_ns_ - current_.t_ns <= timeout_ns_;
  return trainer_active_ ? current_.sticks : p_.pilot_sticks;
}

}  // namespace deckhand::sim
