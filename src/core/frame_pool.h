#pragma once
// Fixed set of frame buffers handed through the pipeline by handle, never copied.
//
// The owner (one thread: capture, replay reader or simulator camera) fills a buffer and lends it
// into the pipeline as a FrameRef; FrameRefs are reference-counted values that any thread may
// copy or drop. When the last FrameRef goes, the buffer becomes reclaimable; the owner collects
// it with reclaim() — that is where the V4L2 driver re-queues it to the kernel. Consumers never
// block and never take a lock; the owner never waits for consumers.
//
// Memory is either allocated once by the pool (replay, simulation) or adopted from outside
// (V4L2 mmap buffers), so the pipeline code is the same for both.
//
// Thread model: FramePool is thread-bound to its owner, except FrameRef operations, which are
// thread-safe. The pool must outlive every FrameRef.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/cacheline.h"
#include "core/image.h"

namespace deckhand {

struct FrameInfo {
  std::int64_t t_capture_ns = 0;  // CLOCK_MONOTONIC (or the dump's timestamp in replay)
  std::uint64_t sequence = 0;     // frame index from the source, gaps = dropped frames
  int width = 0;
  int height = 0;
  std::size_t stride_bytes = 0;
  std::size_t used_bytes = 0;
  PixelFormat format = PixelFormat::kGrey;
};

class FramePool;

class FrameRef {
 public:
  FrameRef() noexcept = default;
  FrameRef(const FrameRef& other) noexcept;
  FrameRef& operator=(const FrameRef& other) noexcept;
  FrameRef(FrameRef&& other) noexcept : pool_(other.pool_), index_(other.index_) {
    other.pool_ = nullptr;
  }
  FrameRef& operator=(FrameRef&& other) noexcept;
  ~FrameRef() { reset(); }

  void reset() noexcept;
  explicit operator bool() const noexcept { return pool_ != nullptr; }
  std::uint32_t index() const noexcept { return index_; }
  const FrameInfo& info() const noexcept;
  std::span<const std::uint8_t> bytes() const noexcept;
  ImageView view() const noexcept;

 private:
  friend class FramePool;
  FrameRef(FramePool* pool, std::uint32_t index) noexcept : pool_(pool), index_(index) {}
  FramePool* pool_ = nullptr;
  std::uint32_t index_ = 0;
};

class FramePool {
 public:
  // Allocates `count` buffers of `bytes_each` (start-up only).
  FramePool(std::size_t count, std::size_t bytes_each);
  // Adopts externally owned memory (e.g. V4L2 mmap); the caller keeps it mapped while the pool
  // lives.
  explicit FramePool(std::vector<std::span<std::uint8_t>> external);
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;
  ~FramePool();

  std::size_t size() const noexcept { return slots_.size(); }

  // ---- owner thread ----
  // A buffer the owner may write, or nullopt when all are lent out (the caller drops a frame).
  std::optional<std::uint32_t> try_claim() noexcept;
  std::span<std::uint8_t> writable(std::uint32_t index) noexcept { return slots_[index].memory; }
  FrameInfo& writable_info(std::uint32_t index) noexcept { return slots_[index].info; }
  // Hands a claimed buffer (or, for adopted memory, one the kernel filled) into the pipeline.
  FrameRef lend(std::uint32_t index) noexcept;
  // Calls fn(index) for each lent buffer whose last FrameRef has gone, and makes it claimable
  // (fn may call mark_external instead, e.g. after re-queueing it to the kernel).
  template <typename Fn>
  std::size_t reclaim(Fn&& fn) noexcept {
    std::size_t n = 0;
    for (std::uint32_t i = 0; i < slots_.size(); ++i) {
      Slot& s = slots_[i];
      if (s.owner_state == OwnerState::kLent && s.refs.load(std::memory_order_acquire) == 0) {
        s.owner_state = OwnerState::kFree;
        fn(i);
        ++n;
      }
    }
    return n;
  }
  // Marks a buffer as held outside the pool (queued in the kernel), so try_claim skips it.
  void mark_external(std::uint32_t index) noexcept {
    slots_[index].owner_state = OwnerState::kExternal;
  }
  std::size_t lent_count() const noexcept;
  // Buffers some FrameRef still points at (any thread may ask; a snapshot). Once every stage
  // has let go of its frames this is 0: anything else is a leaked reference.
  std::size_t held_count() const noexcept;

 private:
  friend class FrameRef;
  enum class OwnerState : std::uint8_t { kFree, kClaimed, kLent, kExternal };
  struct alignas(kCacheLine) Slot {
    std::atomic<std::uint32_t> refs{0};
    OwnerState owner_state = OwnerState::kFree;
    FrameInfo info;
    std::span<std::uint8_t> memory;
  };
  std::unique_ptr<std::uint8_t[]> owned_;
  std::vector<Slot> slots_;
};

}  // namespace deckhand
