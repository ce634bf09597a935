#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "core/alloc_counter.h"
#include "core/spsc_ring.h"

namespace deckhand {
namespace {

TEST(AllocationCounter, CountsNewOnThisThread) {
  ASSERT_TRUE(allocation_counter_active());
  AllocationScope scope;
  auto p = std::make_unique<int>(3);
  std::vector<int> v(100);
  EXPECT_EQ(scope.allocations(), 2u);
  p.reset();
  EXPECT_EQ(scope.deallocations(), 1u);
}

TEST(AllocationCounter, RingOperationsDoNotAllocate) {
  auto ring = std::make_unique<SpscRing<std::uint64_t, 64>>();  // start-up allocation
  AllocationScope scope;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ring->try_push(i);
    ring->try_pop();
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(AllocationCounter, ProcessWideCountSeesOtherThreads) {
  ProcessAllocationScope scope;
  std::thread t([] { auto p = std::make_unique<double>(1.0); });
  t.join();
  EXPECT_GE(scope.allocations(), 1u);
}

}  // namespace
}  // namespace deckhand
