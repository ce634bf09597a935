#pragma once
// Heap allocation counter. Linking deckhand_alloc_counter replaces the global operator
// new/delete (all forms) with counting versions; the counts are per thread and process-wide.
//
//   AllocationScope scope;           // on the thread under test
//   run_the_real_time_path();
//   EXPECT_EQ(scope.allocations(), 0u);
//
// Thread-safe; the per-thread figures count only the calling thread.
#include <cstdint>

namespace deckhand {

struct AllocationCounts {
  std::uint64_t allocations = 0;
  std::uint64_t deallocations = 0;
  std::uint64_t bytes = 0;
};

// True when the counting operator new is linked in (so a zero means "none", not "unknown").
bool allocation_counter_active() noexcept;
AllocationCounts thread_allocation_counts() noexcept;
AllocationCounts process_allocation_counts() noexcept;

class AllocationScope {
 public:
  AllocationScope() noexcept : start_(thread_allocation_counts()) {}
  std::uint64_t allocations() const noexcept {
    return thread_allocation_counts().allocations - start_.allocations;
  }
  std::uint64_t deallocations() const noexcept {
    return thread_allocation_counts().deallocations - start_.deallocations;
  }

 private:
  AllocationCounts start_;
};

class ProcessAllocationScope {
 public:
  ProcessAllocationScope() noexcept : start_(process_allocation_counts()) {}
  std::uint64_t allocations() const noexcept {
    return process_allocation_counts().allocations - start_.allocations;
  }

 private:
  AllocationCounts start_;
};

}  // namespace deckhand
