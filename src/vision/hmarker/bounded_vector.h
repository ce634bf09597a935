#pragma once
// A vector whose storage is allocated once, at construction, and never again: push_back past the
// capacity is refused (returns false) instead of reallocating, so a frame can never allocate on
// the real-time path however many segments or points the scene produces. Callers count the
// refusals (overflow()) and report them.
//
// Reentrant; an instance is thread-bound to the thread that fills it.
#include <cstddef>
#include <cstdint>
#include <memory>

namespace deckhand::hmarker {

template <typename T>
class BoundedVector {
 public:
  BoundedVector() = default;
  explicit BoundedVector(std::size_t capacity)
      : data_(std::make_unique<T[]>(capacity)), capacity_(capacity) {}

  bool push_back(const T& v) noexcept {
    if (size_ == capacity_) {
      ++overflow_;
      return false;
    }
    data_[size_++] = v;
    return true;
  }
  // Slot for in-place filling; nullptr when full.
  T* emplace() noexcept {
    if (size_ == capacity_) {
      ++overflow_;
      return nullptr;
    }
    return &data_[size_++];
  }
  void pop_back() noexcept { --size_; }
  void clear() noexcept {
    size_ = 0;
    overflow_ = 0;
  }
  void resize_down(std::size_t n) noexcept {
    if (n < size_) {
      size_ = n;
    }
  }

  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return capacity_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == capacity_; }
  // Elements refused since the last clear().
  std::uint64_t overflow() const noexcept { return overflow_; }

  T& operator[](std::size_t i) noexcept { return data_[i]; }
  const T& operator[](std::size_t i) const noexcept { return data_[i]; }
  T& back() noexcept { return data_[size_ - 1]; }
  T* begin() noexcept { return data_.get(); }
  T* end() noexcept { return data_.get() + size_; }
  const T* begin() const noexcept { return data_.get(); }
  const T* end() const noexcept { return data_.get() + size_; }
  T* data() noexcept { return data_.get(); }
  const T* data() const noexcept { return data_.get(); }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::uint64_t overflow_ = 0;
};

}  // namespace deckhand::hmarker
