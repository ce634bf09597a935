#pragma once
// Counts of the integrity flags (issue 18) over a run, by flag, so that every estimator that sets
// them (moiré, H marker) is counted by the same code: the replay summary and the daemon's report
// print them.
//
//   cross_check_resolved  the in-frame cross-check disagreed and the frame was re-solved from
//                         its own evidence (kFlagCrossCheckResolved)
//   cross_check_failed    it disagreed beyond 4σ and could not be resolved: the frame is `lost`
//                         (kFlagCrossCheckFailed)
//   history_dropped       the history was past its validity: a first frame (kFlagHistoryDropped)
//
// Value type; not thread-safe (one owner per counter).
#include <cstdint>

#include "vision/pose_estimator.h"

namespace deckhand {

struct IntegrityCounts {
  std::uint64_t cross_check_resolved = 0;
  std::uint64_t cross_check_failed = 0;
  std::uint64_t history_dropped = 0;

  void add(std::uint32_t flags) noexcept {
    cross_check_resolved += (flags & kFlagCrossCheckResolved) != 0 ? 1 : 0;
    cross_check_failed += (flags & kFlagCrossCheckFailed) != 0 ? 1 : 0;
    history_dropped += (flags & kFlagHistoryDropped) != 0 ? 1 : 0;
  }
};

}  // namespace deckhand
