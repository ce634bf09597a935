#pragma once
// Bounded lock-free single-producer / single-consumer ring.
//
// Thread model: one producer thread calls the try_push/try_emplace family, one consumer thread
// calls the try_pop/front family; any thread may call capacity(). Each side is thread-bound to
// its own thread for the life of the ring. Never allocates: the storage lives inside the object,
// so create rings at start-up (typically inside a heap object owned by the pipeline).
//
// Indices run free (std::size_t, wrap is harmless: capacity divides 2^N) and are masked on use.
// Each side keeps a cached copy of the other side's index and reloads it (acquire) only when
// the cache says full/empty; publication is a release store. No seq_cst anywhere.
#include <atomic>
#include <cstddef>
#include <new>
#include <optional>
#include <type_traits>
#include <utility>

#include "core/cacheline.h"

namespace deckhand {

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "SpscRing capacity must be a power of two");
  static_assert(std::is_nothrow_destructible_v<T>);

 public:
  SpscRing() = default;
  ~SpscRing() {
    while (try_pop_discard()) {
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;
  SpscRing(SpscRing&&) = delete;
  SpscRing& operator=(SpscRing&&) = delete;

  static constexpr std::size_t capacity() noexcept { return Capacity; }

  // ---- producer side ----
  template <typename... Args>
  bool try_emplace(Args&&... args) noexcept(std::is_nothrow_constructible_v<T, Args...>) {
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    if (head - producer_.cached_tail == Capacity) {
      producer_.cached_tail = consumer_.tail.load(std::memory_order_acquire);
      if (head - producer_.cached_tail == Capacity) {
        return false;
      }
    }
    ::new (slot(head)) T(std::forward<Args>(args)...);
    producer_.head.store(head + 1, std::memory_order_release);
    return true;
  }
  bool try_push(const T& value) noexcept(std::is_nothrow_copy_constructible_v<T>) {
    return try_emplace(value);
  }
  bool try_push(T&& value) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return try_emplace(std::move(value));
  }

  // ---- consumer side ----
  // Pointer to the oldest element, or nullptr when empty; valid until pop().
  T* front() noexcept {
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    if (tail == consumer_.cached_head) {
      consumer_.cached_head = producer_.head.load(std::memory_order_acquire);
      if (tail == consumer_.cached_head) {
        return nullptr;
      }
    }
    return std::launder(reinterpret_cast<T*>(slot(tail)));
  }
  // Removes the element front() returned. Precondition: front() != nullptr.
  void pop() noexcept {
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    std::launder(reinterpret_cast<T*>(slot(tail)))->~T();
    consumer_.tail.store(tail + 1, std::memory_order_release);
  }
  bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    T* item = front();
    if (item == nullptr) {
      return false;
    }
    out = std::move(*item);
    pop();
    return true;
  }
  std::optional<T> try_pop() noexcept(std::is_nothrow_move_constructible_v<T>) {
    T* item = front();
    if (item == nullptr) {
      return std::nullopt;
    }
    std::optional<T> out(std::move(*item));
    pop();
    return out;
  }

  // Either side; exact only when the other side is idle.
  std::size_t size_approx() const noexcept {
    const std::size_t head = producer_.head.load(std::memory_order_acquire);
    const std::size_t tail = consumer_.tail.load(std::memory_order_acquire);
    return head - tail;
  }
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  bool try_pop_discard() noexcept {
    if (front() == nullptr) {
      return false;
    }
    pop();
    return true;
  }
  void* slot(std::size_t index) noexcept { return &storage_[index & (Capacity - 1)]; }

  struct alignas(kCacheLine) ProducerSide {
    std::atomic<std::size_t> head{0};
    std::size_t cached_tail = 0;
  };
  struct alignas(kCacheLine) ConsumerSide {
    std::atomic<std::size_t> tail{0};
    std::size_t cached_head = 0;
  };
  struct Storage {
    alignas(T) std::byte bytes[sizeof(T)];
  };

  ProducerSide producer_;
  ConsumerSide consumer_;
  alignas(kCacheLine) Storage storage_[Capacity];
};

}  // namespace deckhand
