#include "core/frame_pool.h"

#include <cstring>

namespace deckhand {

FrameRef::FrameRef(const FrameRef& other) noexcept : pool_(other.pool_), index_(other.index_) {
  if (pool_ != nullptr) {
    pool_->slots_[index_].refs.fetch_add(1, std::memory_order_relaxed);
  }
}

FrameRef& FrameRef::operator=(const FrameRef& other) noexcept {
  if (this != &other) {
    FrameRef copy(other);
    *this = std::move(copy);
  }
  return *this;
}

FrameRef& FrameRef::operator=(FrameRef&& other) noexcept {
  if (this != &other) {
    reset();
    pool_ = other.pool_;
    index_ = other.index_;
    other.pool_ = nullptr;
  }
  return *this;
}

void FrameRef::reset() noexcept {
  if (pool_ != nullptr) {
    // Release: this consumer's reads of the buffer happen before the owner reuses it.
    pool_->slots_[index_].refs.fetch_sub(1, std::memory_order_acq_rel);
    pool_ = nullptr;
  }
}

const FrameInfo& FrameRef::info() const noexcept {
  return pool_->slots_[index_].info;
}

std::span<const std::uint8_t> FrameRef::bytes() const noexcept {
  const auto& s = pool_->slots_[index_];
  return {s.memory.data(), s.info.used_bytes};
}

ImageView FrameRef::view() const noexcept {
  const auto& s = pool_->slots_[index_];
  ImageView v;
  v.data = s.memory.data();
  v.width = s.info.width;
  v.height = s.info.height;
  v.stride_bytes = s.info.stride_bytes;
  v.format = s.info.format;
  return v;
}

FramePool::FramePool(std::size_t count, std::size_t bytes_each)
    : owned_(new std::uint8_t[count * bytes_each]()), slots_(count) {
  for (std::size_t i = 0; i < count; ++i) {
    slots_[i].memory = {owned_.get() + i * bytes_each, bytes_each};
  }
}

FramePool::FramePool(std::vector<std::span<std::uint8_t>> external) : slots_(external.size()) {
  for (std::size_t i = 0; i < external.size(); ++i) {
    slots_[i].memory = external[i];
  }
}

FramePool::~FramePool() = default;

std::optional<std::uint32_t> FramePool::try_claim() noexcept {
  reclaim([](std::uint32_t) {});
  for (std::uint32_t i = 0; i < slots_.size(); ++i) {
    if (slots_[i].owner_state == OwnerState::kFree) {
      slots_[i].owner_state = OwnerState::kClaimed;
      return i;
    }
  }
  return std::nullopt;
}

FrameRef FramePool::lend(std::uint32_t index) noexcept {
  Slot& s = slots_[index];
  s.owner_state = OwnerState::kLent;
  s.refs.store(1, std::memory_order_release);
  return FrameRef(this, index);
}

std::size_t FramePool::held_count() const noexcept {
  std::size_t n = 0;
  for (const Slot& s : slots_) {
    n += s.refs.load(std::memory_order_acquire) != 0 ? 1 : 0;
  }
  return n;
}

std::size_t FramePool::lent_count() const noexcept {
  std::size_t n = 0;
  for (const Slot& s : slots_) {
    n += s.owner_state == OwnerState::kLent ? 1 : 0;
  }
  return n;
}

}  // namespace deckhand
