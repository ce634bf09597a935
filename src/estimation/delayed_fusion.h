#pragma once
// Out-of-sequence measurement handling by re-propagation from a state buffer.
//
// Vision arrives 50–100 ms after its capture. The filter keeps, for each of the last N IMU
// samples, the sample and the posterior state at its time. A measurement captured at t is fused
// into the step of the first IMU sample at or after t (the filter compensates the sub-step
// offset); when it arrives after that step was taken, the buffer rewinds to the step before,
// and re-runs propagation and every buffered measurement in time order up to now. The result is
// therefore a function of the time-stamped inputs only, not of their arrival order: a delayed
// measurement gives exactly (bit for bit) the state it would have given on time. This is the
// re-propagation alternative to PX4 EKF2's delayed horizon + output predictor; it costs one
// propagation per buffered IMU step per late measurement (see docs/performance.md) and needs no
// output-predictor tuning.
//
// Filter is ErrorStateEkf or PerAxisFilter (State, initial, propagate, fuse_vision, fuse_range,
// fuse_deck_plane).
// Buffers are allocated once in the constructor. Thread-bound to the estimator thread; no
// allocation, lock or system call after construction.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "estimation/samples.h"

namespace deckhand::est {

struct DelayStats {
  std::uint64_t measurements_too_late = 0;  // older than the buffer: dropped
  std::uint64_t measurements_dropped = 0;   // buffer of pending measurements full: oldest dropped
  std::uint64_t replays = 0;                // late measurements that rewound the filter
  std::uint64_t replayed_steps = 0;
  std::uint32_t max_replay_steps = 0;
};

template <class Filter>
class DelayedFusion {
 public:
  using State = typename Filter::State;
  static constexpr std::size_t kMaxMeasurements = 64;

  enum class Result : std::uint8_t { kFused, kPending, kTooLate };

  DelayedFusion(const Filter& filter, std::size_t slots)
      : filter_(filter),
        capacity_(std::max<std::size_t>(slots, 2)),
        slots_(std::make_unique<Slot[]>(capacity_)),
        meas_(std::make_unique<Measurement[]>(kMaxMeasurements)) {}
  DelayedFusion(const DelayedFusion&) = delete;
  DelayedFusion& operator=(const DelayedFusion&) = delete;

  // Precondition: cur.t_ns greater than the previous sample's (the caller validates).
  void add_imu(const ImuSample& cur) {
    if (count_ == 0) {
      Slot& first = slot(0);
      first.imu = cur;
      first.post = filter_.initial(cur);
      count_ = 1;
      return;
    }
    const Slot& prev = slot(count_ - 1);
    State s = prev.post;
    filter_.propagate(s, prev.imu, cur);
    fuse_between(s, prev.imu.t_ns, cur.t_ns);
    if (count_ == capacity_) {
      head_ = (head_ + 1) % capacity_;
      --count_;
      prune(slot(0).imu.t_ns);
    }
    Slot& next = slot(count_);
    next.imu = cur;
    next.post = s;
    ++count_;
  }

  Result add_vision(const VisionSample& m) {
    Measurement x;
    x.t_ns = m.t_ns;
    x.kind = Kind::kVision;
    x.vision = m;
    return add(x);
  }
  Result add_range(const RangeSample& r) {
    Measurement x;
    x.t_ns = r.t_ns;
    x.kind = Kind::kRange;
    x.range = r;
    return add(x);
  }

  Result add_deck_plane(const DeckPlaneSample& d) {
    Measurement x;
    x.t_ns = d.t_ns;
    x.kind = Kind::kDeck;
    x.deck = d;
    return add(x);
  }

  bool empty() const noexcept { return count_ == 0; }
  // Newest posterior. Precondition: !empty().
  const State& latest() const noexcept { return slot(count_ - 1).post; }
  std::int64_t latest_t_ns() const noexcept { return count_ ? slot(count_ - 1).imu.t_ns : 0; }
  std::int64_t oldest_t_ns() const noexcept { return count_ ? slot(0).imu.t_ns : 0; }
  std::size_t pending() const noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < meas_count_; ++i) {
      n += meas_[i].t_ns > latest_t_ns() ? 1 : 0;
    }
    return n;
  }
  const DelayStats& stats() const noexcept { return stats_; }
  const Filter& filter() const noexcept { return filter_; }

 private:
  enum class Kind : std::uint8_t { kVision = 0, kRange = 1, kDeck = 2 };
  struct Measurement {
    std::int64_t t_ns = 0;
    Kind kind = Kind::kVision;
    VisionSample vision;
    RangeSample range;
    DeckPlaneSample deck;
  };
  struct Slot {
    ImuSample imu;
    State post;
  };

  Slot& slot(std::size_t i) noexcept { return slots_[(head_ + i) % capacity_]; }
  const Slot& slot(std::size_t i) const noexcept { return slots_[(head_ + i) % capacity_]; }

  static bool before(const Measurement& a, const Measurement& b) noexcept {
    return a.t_ns < b.t_ns || (a.t_ns == b.t_ns && a.kind < b.kind);
  }

  Result add(const Measurement& x) {
    if (count_ == 0 || x.t_ns <= slot(0).imu.t_ns) {
      ++stats_.measurements_too_late;
      return Result::kTooLate;
    }
    if (meas_count_ == kMaxMeasurements) {
      // Drop the oldest: it is the least likely to matter for the present.
      std::move(&meas_[1], &meas_[meas_count_], &meas_[0]);
      --meas_count_;
      ++stats_.measurements_dropped;
    }
    // Sorted insert; equal keys keep arrival order.
    std::size_t pos = meas_count_;
    while (pos > 0 && before(x, meas_[pos - 1])) {
      meas_[pos] = meas_[pos - 1];
      --pos;
    }
    meas_[pos] = x;
    ++meas_count_;
    if (x.t_ns > latest_t_ns()) {
      return Result::kPending;
    }
    replay_from(x.t_ns);
    return Result::kFused;
  }

  // Rewinds to the step before the one that owns time t and re-runs everything after it.
  void replay_from(std::int64_t t_ns) {
    std::size_t k = 1;
    while (k < count_ && slot(k).imu.t_ns < t_ns) {
      ++k;
    }
    State s = slot(k - 1).post;
    for (std::size_t j = k; j < count_; ++j) {
      filter_.propagate(s, slot(j - 1).imu, slot(j).imu);
      fuse_between(s, slot(j - 1).imu.t_ns, slot(j).imu.t_ns);
      slot(j).post = s;
    }
    const auto steps = static_cast<std::uint32_t>(count_ - k);
    ++stats_.replays;
    stats_.replayed_steps += steps;
    stats_.max_replay_steps = std::max(stats_.max_replay_steps, steps);
  }

  // Fuses the buffered measurements with t in (t0, t1], in time order.
  void fuse_between(State& s, std::int64_t t0, std::int64_t t1) {
    for (std::size_t i = 0; i < meas_count_; ++i) {
      const Measurement& m = meas_[i];
      if (m.t_ns <= t0) {
        continue;
      }
      if (m.t_ns > t1) {
        break;
      }
      switch (m.kind) {
        case Kind::kVision: filter_.fuse_vision(s, m.vision); break;
        case Kind::kRange: filter_.fuse_range(s, m.range); break;
        case Kind::kDeck: filter_.fuse_deck_plane(s, m.deck); break;
      }
    }
  }

  // Forgets measurements that no replay can reach any more.
  void prune(std::int64_t oldest_t_ns) {
    std::size_t drop = 0;
    while (drop < meas_count_ && meas_[drop].t_ns <= oldest_t_ns) {
      ++drop;
    }
    if (drop > 0) {
      std::move(&meas_[drop], &meas_[meas_count_], &meas_[0]);
      meas_count_ -= drop;
    }
  }

  Filter filter_;
  std::size_t capacity_;
  std::unique_ptr<Slot[]> slots_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::unique_ptr<Measurement[]> meas_;
  std::size_t meas_count_ = 0;
  DelayStats stats_;
};

}  // namespace deckhand::est
