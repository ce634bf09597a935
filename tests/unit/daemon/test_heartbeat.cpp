#include <gtest/gtest.h>

#include "core/clock.h"
#include "pipeline/heartbeat.h"

namespace deckhand {
namespace {

TEST(Heartbeat, StaleThreadIsNamed) {
  HeartbeatBoard board;
  const auto ppm = board.add("ppm", 100 * kNsPerMs);
  const auto vision = board.add("vision", 500 * kNsPerMs);
  const std::int64_t t0 = monotonic_ns();
  board.beat(ppm, t0);
  board.beat(vision, t0);
  EXPECT_EQ(board.first_stale(t0 + 50 * kNsPerMs), -1);
  board.beat(vision, t0 + 150 * kNsPerMs);
  EXPECT_EQ(board.first_stale(t0 + 150 * kNsPerMs), static_cast<int>(ppm));
  EXPECT_EQ(board.name(ppm), "ppm");
  board.beat(ppm, t0 + 160 * kNsPerMs);
  EXPECT_EQ(board.first_stale(t0 + 170 * kNsPerMs), -1);
  EXPECT_EQ(board.first_stale(t0 + 700 * kNsPerMs), static_cast<int>(ppm));
}

}  // namespace
}  // namespace deckhand
