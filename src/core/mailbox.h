#pragma once
// "Latest value" mailbox: a triple buffer. The writer never waits for the reader and the reader
// always gets the newest complete value; a torn read is impossible because the reader only
// touches a buffer that the writer has handed over and will not write again until the reader
// hands it back.
//
// Thread model: one writer thread (publish) and one reader thread (read/latest), each
// thread-bound; T needs to be copy-assignable and default-constructible. Never allocates unless
// T's copy assignment does.
#include <atomic>
#include <cstdint>

#include "core/cacheline.h"

namespace deckhand {

template <typename T>
class Mailbox {
 public:
  Mailbox() = default;
  explicit Mailbox(const T& initial) : buffers_{{initial}, {initial}, {initial}} {}
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;

  // ---- writer ----
  void publish(const T& value) {
    buffers_[writer_.index].value = value;
    publish_written();
  }
  // In-place construction for large T: fill writable(), then publish_written().
  T& writable() noexcept { return buffers_[writer_.index].value; }
  void publish_written() noexcept {
    const std::uint32_t prev = middle_.exchange(writer_.index | kFresh, std::memory_order_acq_rel);
    writer_.index = prev & kIndexMask;
    ++writer_.published;
  }
  std::uint64_t published() const noexcept { return writer_.published; }

  // ---- reader ----
  // Takes the newest value if one arrived since the last call; returns true if it did.
  bool refresh() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) {
      return false;
    }
    const std::uint32_t prev = middle_.exchange(reader_.index, std::memory_order_acq_rel);
    reader_.index = prev & kIndexMask;
    return true;
  }
  // The value taken by the last refresh() (T{} / the initial value before the first publish).
  const T& latest() const noexcept { return buffers_[reader_.index].value; }
  // The same slot, for a reader that moves the value out (a handle it takes ownership of).
  T& taken() noexcept { return buffers_[reader_.index].value; }
  // refresh() + copy out; returns whether it is newer than the previous read.
  bool read(T& out) {
    const bool fresh = refresh();
    out = latest();
    return fresh;
  }

 private:
  static constexpr std::uint32_t kIndexMask = 0x3;
  static constexpr std::uint32_t kFresh = 0x4;

  struct alignas(kCacheLine) Slot {
    T value{};
  };
  struct alignas(kCacheLine) WriterSide {
    std::uint32_t index = 0;
    std::uint64_t published = 0;
  };
  struct alignas(kCacheLine) ReaderSide {
    std::uint32_t index = 1;
  };

  Slot buffers_[3];
  WriterSide writer_;
  ReaderSide reader_;
  alignas(kCacheLine) std::atomic<std::uint32_t> middle_{2};
};

}  // namespace deckhand
