#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/spsc_ring.h"

namespace deckhand {
namespace {

TEST(SpscRing, FillsToCapacityThenRefuses) {
  SpscRing<int, 8> ring;
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(ring.try_push(i));
  }
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_EQ(ring.size_approx(), 8u);
  for (int i = 0; i < 8; ++i) {
    auto v = ring.try_pop();
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(*v, i);
  }
  EXPECT_FALSE(ring.try_pop().has_value());
  EXPECT_TRUE(ring.try_push(5));  // space again after draining
}

TEST(SpscRing, WrapsManyTimes) {
  SpscRing<std::uint32_t, 4> ring;
  std::uint32_t next_out = 0;
  for (std::uint32_t i = 0; i < 10'000; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    if (i % 3 == 2) {
      while (auto v = ring.try_pop()) {
        ASSERT_EQ(*v, next_out++);
      }
    }
  }
}

struct Tracked {
  static inline int alive = 0;
  std::string payload;
  explicit Tracked(std::string p) : payload(std::move(p)) { ++alive; }
  Tracked(const Tracked& o) : payload(o.payload) { ++alive; }
  Tracked(Tracked&& o) noexcept : payload(std::move(o.payload)) { ++alive; }
  Tracked& operator=(Tracked&& o) noexcept {
    payload = std::move(o.payload);
    return *this;
  }
  ~Tracked() { --alive; }
};

TEST(SpscRing, NonTriviallyCopyablePayloadsAreConstructedAndDestroyed) {
  Tracked::alive = 0;
  {
    SpscRing<Tracked, 16> ring;
    for (int i = 0; i < 10; ++i) {
      ASSERT_TRUE(ring.try_emplace("item-" + std::to_string(i) + std::string(40, 'x')));
    }
    EXPECT_EQ(Tracked::alive, 10);
    auto first = ring.try_pop();
    ASSERT_TRUE(first);
    EXPECT_EQ(first->payload.substr(0, 6), "item-0");
    EXPECT_EQ(Tracked::alive, 10);  // 9 in the ring + the popped one
  }
  EXPECT_EQ(Tracked::alive, 0);  // the ring destroyed what it still held
}

TEST(SpscRing, MoveOnlyPayload) {
  SpscRing<std::unique_ptr<int>, 4> ring;
  ASSERT_TRUE(ring.try_push(std::make_unique<int>(42)));
  std::unique_ptr<int> out;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(*out, 42);
}

TEST(SpscRing, IndicesLiveOnSeparateCacheLines) {
  // The layout promise the benchmarks rely on: producer and consumer state never share a line.
  using Ring = SpscRing<int, 64>;
  EXPECT_GE(alignof(Ring), kCacheLine);
  EXPECT_GE(sizeof(Ring), 3 * kCacheLine);
}

void pin_to(int cpu) {
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  if (n <= 1) {
    return;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu % n, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

// Tens of millions of items across two pinned threads: every item arrives once, in order.
// Runs under TSan in CI (the ring must be race-free, not just lucky).
TEST(SpscRing, StressTwoPinnedThreadsNoLossNoDuplication) {
  struct Item {
    std::uint64_t seq;
    std::uint64_t check;  // derived from seq: a torn or stale slot would not match
  };
  static SpscRing<Item, 1024> ring;
#if defined(__SANITIZE_THREAD__)
  constexpr std::uint64_t kItems = 10'000'000;
#else
  constexpr std::uint64_t kItems = 20'000'000;
#endif
  std::thread producer([] {
    pin_to(1);
    for (std::uint64_t i = 0; i < kItems;) {
      if (ring.try_push(Item{i, i * 0x9E3779B97F4A7C15ull})) {
        ++i;
      }
    }
  });
  cpu_set_t saved;
  pthread_getaffinity_np(pthread_self(), sizeof saved, &saved);
  pin_to(0);
  std::uint64_t expected = 0;
  std::uint64_t errors = 0;
  while (expected < kItems) {
    if (Item* it = ring.front()) {
      errors += (it->seq != expected) + (it->check != expected * 0x9E3779B97F4A7C15ull);
      ring.pop();
      ++expected;
    }
  }
  producer.join();
  pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
  EXPECT_EQ(errors, 0u);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(ring.try_pop().has_value());
}

}  // namespace
}  // namespace deckhand
