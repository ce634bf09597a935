#include "rc/ppm_timeline.h"

namespace deckhand {

void make_ppm_edges(const ChannelFrame& frame, const PpmTiming& timing, std::int64_t start_ns,
                    PpmFrameEdges& out) noexcept {
  const std::uint8_t active = timing.idle_high ? 0 : 1;
  const auto idle = static_cast<std::uint8_t>(1 - active);
  std::int64_t t = start_ns;
  int k = 0;
  for (int i = 0; i <= frame.count && i <= ChannelFrame::kMaxChannels; ++i) {
    out.edges[static_cast<std::size_t>(k++)] = {t, active};
    out.edges[static_cast<std::size_t>(k++)] = {t + timing.separator_ns, idle};
    if (i < frame.count) {
      t += frame.width_ns[static_cast<std::size_t>(i)];
    }
  }
  out.count = k;
}

}  // namespace deckhand
