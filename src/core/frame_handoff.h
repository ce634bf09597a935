#pragma once
// Camera → vision hand-over where the newest frame wins.
//
// A queue is the wrong shape between a camera and a slower consumer: when vision falls behind,
// every frame in a queue adds its age to the next pose (a 4-deep ring behind 0.2 s frames made
// poses 0.7 s old, past the estimator's fusion window), and a full queue turns the *newest*
// frames away. Here the producer offers each frame; one that vision has not taken by the time a
// newer one arrives goes back to its pool at once, on the producer's thread. At most one frame
// waits, so the buffers held are one waiting and one being processed.
//
// Thread model: one producer (offer) and one consumer (take), each thread-bound; lock-free and
// allocation-free (a Mailbox of FrameRef). release_all() only after both have stopped.
#include "core/frame_pool.h"
#include "core/mailbox.h"

namespace deckhand {

class FrameHandoff {
 public:
  FrameHandoff() = default;
  FrameHandoff(const FrameHandoff&) = delete;
  FrameHandoff& operator=(const FrameHandoff&) = delete;

  // Producer. True when the offer displaced a frame the consumer never took (now released).
  bool offer(FrameRef&& frame) noexcept {
    box_.writable() = std::move(frame);
    box_.publish_written();
    // The slot handed back is the previous waiting frame if nobody took it, else empty (the
    // consumer moves every frame it takes out of its slot).
    FrameRef& back = box_.writable();
    const bool displaced = static_cast<bool>(back);
    back.reset();
    return displaced;
  }

  // Consumer. Moves the newest frame offered since the last take into `out`; false if none.
  bool take(FrameRef& out) noexcept {
    if (!box_.refresh()) {
      return false;
    }
    out = std::move(box_.taken());
    return static_cast<bool>(out);
  }

  // Lets go of whatever is still held; both threads must have stopped.
  void release_all() noexcept {
    box_.writable().reset();
    box_.refresh();
    box_.taken().reset();
  }

 private:
  Mailbox<FrameRef> box_;
};

}  // namespace deckhand
