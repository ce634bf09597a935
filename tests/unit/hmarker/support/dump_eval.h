#pragma once
// Integrity bookkeeping shared by the issue-18 tests and the integrity tool
// (bench/hmarker/hmarker_integrity): frame sets with truth — a GREY dump written by the
// independent renderer (tests/unit/hmarker/independent/h1_render.py: DUMP, DUMP.ts.csv,
// DUMP.truth.csv) or renderer scenarios — replayed in a chosen order, and the per-axis
// error / σ figures of the result.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evaluate.h"
#include "geometry/pose.h"
#include "vision/pose_estimator.h"

namespace deckhand::hmarker::test {

struct FrameSet {
  int width = 0, height = 0;
  std::vector<std::vector<std::uint8_t>> frames;  // GREY
  std::vector<std::int64_t> t_ns;
  std::vector<Pose> truth;
};

// DUMP with DUMP.ts.csv and DUMP.truth.csv beside it; throws std::runtime_error naming the file
// and line on bad input.
FrameSet load_dump(const std::string& path, int width, int height);

struct FrameResult {
  std::size_t index = 0;  // into the FrameSet
  VisionMeasurement m;
  PoseError e{};  // valid when m.ok()
};

// Runs `est` over `order` (indices into `set`), stamping frame k of the run with `t_ns[k]`
// (or the set's own stamps when `t_ns` is empty); `reset_each` resets before every frame.
std::vector<FrameResult> run_order(PoseEstimator& est, const FrameSet& set,
                                   const std::vector<std::size_t>& order,
                                   const std::vector<std::int64_t>& t_ns, bool reset_each);

// A seeded permutation of 0..n-1 (std::mt19937_64 with a Fisher–Yates of its own, so the same
// on every standard library).
std::vector<std::size_t> shuffled(std::size_t n, std::uint64_t seed);

// Per axis (x y z roll pitch yaw): |error| / σ over the ok frames.
struct SigmaStats {
  int n = 0;
  std::array<double, 6> median_ratio{};
  std::array<double, 6> within5{};  // share with |error| ≤ 5σ
  std::array<double, 6> max_ratio{};
};
SigmaStats sigma_stats(const std::vector<FrameResult>& r, double sigma_scale = 1.0);
double output_sigma(const VisionMeasurement& m, int axis);  // √Σ(axis, axis)
double error_of(const PoseError& e, int axis);

}  // namespace deckhand::hmarker::test
