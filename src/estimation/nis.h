#pragma once
// The normalised innovation squared (NIS) of every measurement update (issue 18): νᵀ S⁻¹ ν, with
// ν the innovation and S = H P Hᵀ + R its predicted covariance. When the filter's model — and
// above all the measurement noise R it is told — is honest, each update's NIS is χ²(dof) and the
// mean of N of them lies inside the χ² band of a mean: [χ²_{0.025}(N·dof), χ²_{0.975}(N·dof)] / N.
// A mean far below it says R is too large (the filter under-weights the sensor), far above it
// too small. The counters live in the filter state (FusionCounters), so a replay after a late
// measurement recounts exactly as on time. Value types; reentrant; nothing allocates.
#include <cmath>
#include <cstdint>

namespace deckhand::est {

struct NisChannel {
  std::uint32_t dof = 0;       // degrees of freedom of one update (3 for a position, ...)
  std::uint32_t count = 0;     // updates the gate accepted (their NIS is in `sum`)
  std::uint32_t gated = 0;     // updates the gate refused (NIS beyond it; not in `sum`)
  double sum = 0.0;            // Σ NIS over the accepted updates
  double last = 0.0;           // the newest update's NIS, accepted or not
  std::uint32_t last_seq = 0;  // count + gated after the newest update

  // One update's NIS (a non-finite one, from a singular S, is counted as gated).
  void add(double nis, std::uint32_t update_dof, bool accepted) noexcept {
    dof = update_dof;
    last = nis;
    if (accepted && std::isfinite(nis)) {
      ++count;
      sum += nis;
    } else {
      ++gated;
    }
    last_seq = count + gated;
  }
  double mean() const noexcept { return count > 0 ? sum / count : 0.0; }
};

// Per kind of update. Vision is fused as up to three sequential updates (position, yaw, the
// tilt when vision measures it); with independent noise their NIS add up to the joint one.
struct NisCounters {
  NisChannel vision_position;
  NisChannel vision_yaw;
  NisChannel vision_tilt;
  NisChannel range;
  NisChannel deck;
};

// The two-sided 95 % band of the mean of `count` χ²(dof) values, and whether `mean` is inside.
struct NisBand {
  double lo = 0.0, hi = 0.0;
  bool inside(double mean) const noexcept { return mean >= lo && mean <= hi; }
};
NisBand nis_band(std::uint32_t count, std::uint32_t dof, double probability = 0.95);
inline NisBand nis_band(const NisChannel& c, double probability = 0.95) {
  return nis_band(c.count, c.dof, probability);
}

// The difference of two snapshots (the updates between them), for a window of a run.
inline NisChannel nis_between(const NisChannel& before, const NisChannel& after) noexcept {
  NisChannel d = after;
  d.count = after.count - before.count;
  d.gated = after.gated - before.gated;
  d.sum = after.sum - before.sum;
  return d;
}

}  // namespace deckhand::est
