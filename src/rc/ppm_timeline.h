#pragma once
// The edges of one PPM frame: N channel slots, each opened by a separator pulse, then the sync
// gap, opened by one more pulse. Used by the file emitter (the timeline the simulator and tests
// read) and by the GPIO emitter (the edges it bit-bangs). Reentrant; never allocates.
#include <array>
#include <cstdint>

#include "rc/channel_frame.h"

namespace deckhand {

struct PpmEdge {
  std::int64_t t_ns = 0;
  std::uint8_t level = 0;  // line level after the edge
};

struct PpmFrameEdges {
  static constexpr int kMaxEdges = 2 * (ChannelFrame::kMaxChannels + 1);
  std::array<PpmEdge, kMaxEdges> edges{};
  int count = 0;
};

// Edges of `frame` sent at `start_ns` (the first pulse's leading edge). The caller has checked
// that the frame fits its period (validate_ppm_config); the sync gap is what remains.
void make_ppm_edges(const ChannelFrame& frame, const PpmTiming& timing, std::int64_t start_ns,
                    PpmFrameEdges& out) noexcept;

}  // namespace deckhand
