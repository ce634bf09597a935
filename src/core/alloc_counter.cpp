// Counting replacements for the global allocation functions. malloc itself is not replaced:
// the sanitizers own it, and C++ code on the real-time path allocates through operator new
// (Eigen is used with fixed-size types only, which never allocate).
#include "core/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace deckhand {

namespace {
thread_local AllocationCounts t_counts;
std::atomic<std::uint64_t> g_allocations{0};
std::atomic<std::uint64_t> g_deallocations{0};
std::atomic<std::uint64_t> g_bytes{0};

void count_alloc(std::size_t n) noexcept {
  ++t_counts.allocations;
  t_counts.bytes += n;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(n, std::memory_order_relaxed);
}
void count_free() noexcept {
  ++t_counts.deallocations;
  g_deallocations.fetch_add(1, std::memory_order_relaxed);
}

void* allocate(std::size_t n) {
  count_alloc(n);
  for (;;) {
    if (void* p = std::malloc(n == 0 ? 1 : n)) {
      return p;
    }
    std::new_handler h = std::get_new_handler();
    if (h == nullptr) {
      throw std::bad_alloc();
    }
    h();
  }
}

void* allocate_aligned(std::size_t n, std::align_val_t align) {
  count_alloc(n);
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = ((n == 0 ? 1 : n) + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded)) {
    return p;
  }
  throw std::bad_alloc();
}
}  // namespace

bool allocation_counter_active() noexcept {
  return true;
}
AllocationCounts thread_allocation_counts() noexcept {
  return t_counts;
}
AllocationCounts process_allocation_counts() noexcept {
  return {g_allocations.load(std::memory_order_relaxed),
          g_deallocations.load(std::memory_order_relaxed), g_bytes.load(std::memory_order_relaxed)};
}

}  // namespace deckhand

void* operator new(std::size_t n) {
  return deckhand::allocate(n);
}
void* operator new[](std::size_t n) {
  return deckhand::allocate(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return deckhand::allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return deckhand::allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) {
  return deckhand::allocate_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return deckhand::allocate_aligned(n, a);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return deckhand::allocate_aligned(n, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return deckhand::allocate_aligned(n, a);
  } catch (...) {
    return nullptr;
  }
}

void operator delete(void* p) noexcept {
  if (p != nullptr) {
    deckhand::count_free();
    std::free(p);
  }
}
void operator delete[](void* p) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  operator delete(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  operator delete(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  operator delete(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  operator delete(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  operator delete(p);
}
