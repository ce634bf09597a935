#pragma once
// Turns the driver's 32-bit buffer sequence numbers into a 64-bit frame index whose gaps are
// exactly the frames lost. Drivers start counting at arbitrary values and restart on every
// STREAMON, so, as libcamera does, the first frame of each streaming session is the origin;
// after a reconnect the index carries on from where the previous session stopped, so indices
// never repeat. A count that goes backwards mid-session is a driver restart, not 4 billion
// drops. Reentrant value type.
#include <cstdint>

namespace deckhand::camera {

class SequenceTracker {
 public:
  struct Step {
    std::uint64_t index = 0;    // frame index to publish
    std::uint64_t dropped = 0;  // frames lost just before this one
    bool restarted = false;     // the driver's count went backwards or repeated
  };

  // A new streaming session begins: the next sequence number seen is its origin.
  void new_session() noexcept { have_last_ = false; }

  Step observe(std::uint32_t sequence) noexcept {
    Step s;
    if (!have_last_) {
      have_last_ = true;
      last_ = sequence;
      s.index = next_index_++;
      return s;
    }
    // Modulo 2^32, so the wrap from 0xffffffff to 0 is an ordinary step of one.
    const std::uint32_t delta = sequence - last_;
    last_ = sequence;
    if (delta == 0 || delta > 0x8000'0000u) {
      ++restarts_;
      s.restarted = true;
      s.index = next_index_++;
      return s;
    }
    s.dropped = delta - 1u;
    dropped_ += s.dropped;
    next_index_ += s.dropped;
    s.index = next_index_++;
    return s;
  }

  std::uint64_t dropped() const noexcept { return dropped_; }
  std::uint64_t restarts() const noexcept { return restarts_; }
  std::uint64_t next_index() const noexcept { return next_index_; }

 private:
  bool have_last_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t next_index_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t restarts_ = 0;
};

}  // namespace deckhand::camera
