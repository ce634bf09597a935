// PPM edge timeline: slot lengths, separators, polarity, the sync remainder.
#include <gtest/gtest.h>

#include "rc/ppm_timeline.h"

namespace deckhand {
namespace {

TEST(PpmTimeline, EdgesOfAFrame) {
  ChannelFrame f;
  f.count = 4;
  f.width_ns = {1'500'000, 1'200'000, 1'000'000, 2'000'000};
  PpmTiming t;
  PpmFrameEdges e;
  make_ppm_edges(f, t, 1'000, e);
  ASSERT_EQ(e.count, 10);
  std::int64_t start = 1'000;
  for (int i = 0; i <= 4; ++i) {
    EXPECT_EQ(e.edges[static_cast<std::size_t>(2 * i)].t_ns, start);
    EXPECT_EQ(e.edges[static_cast<std::size_t>(2 * i)].level, 1);
    EXPECT_EQ(e.edges[static_cast<std::size_t>(2 * i + 1)].t_ns, start + 300'000);
    EXPECT_EQ(e.edges[static_cast<std::size_t>(2 * i + 1)].level, 0);
    if (i < 4) {
      start += f.width_ns[static_cast<std::size_t>(i)];
    }
  }
  // The sync gap is what the period leaves.
  EXPECT_EQ(1'000 + t.period_ns - e.edges[8].t_ns, 22'500'000 - 5'700'000);
}

TEST(PpmTimeline, IdleHighInvertsLevels) {
  ChannelFrame f;
  f.count = 1;
  f.width_ns[0] = 1'500'000;
  PpmTiming t;
  t.idle_high = true;
  PpmFrameEdges e;
  make_ppm_edges(f, t, 0, e);
  ASSERT_EQ(e.count, 4);
  EXPECT_EQ(e.edges[0].level, 0);
  EXPECT_EQ(e.edges[1].level, 1);
  EXPECT_EQ(e.edges[3].level, 1);
}

}  // namespace
}  // namespace deckhand
