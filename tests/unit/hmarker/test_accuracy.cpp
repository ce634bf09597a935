// Accuracy on renderer sequences against the goals (the full table with more frames is
// bench/hmarker/hmarker_accuracy → docs/accuracy.md). Label "slow".
#include <gtest/gtest.h>

#include "evaluate.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

namespace deckhand::hmarker {
namespace {

using test::Condition;

test::Scenes& scenes() {
  static test::Scenes s(DECKHAND_SOURCE_DIR);
  return s;
}

test::AccuracyStats run(Condition c, int n, std::uint64_t seed, const HMarkerSettings& s = {}) {
  const auto seq = test::make_sequence(c, n, seed, scenes().target, scenes().camera.model);
  HMarkerEstimator est(scenes().camera, scenes().target, s);
  test::AccuracyStats st;
  for (int i = 0; i < n; ++i) {
    const auto img = scenes().render(seq[static_cast<std::size_t>(i)]);
    const auto m = est.process(make_view(img, PixelFormat::kGrey, 752, 480),
                               static_cast<std::uint64_t>(i), i * 50'000'000LL);
    st.add(m, seq[static_cast<std::size_t>(i)].request.target_from_body);
  }
  return st;
}

constexpr double kCm = 0.01;
double deg(double r) {
  return rad_to_deg(r);
}

TEST(HMarkerAccuracy, CleanMeetsTheGoal) {
  const auto s = run(Condition::kClean, 60, 101);
  EXPECT_GE(s.detection_rate(), 0.98);
  EXPECT_LT(s.rmse(0), 0.3 * kCm);
  EXPECT_LT(s.rmse(1), 0.3 * kCm);
  EXPECT_LT(s.rmse(2), 0.3 * kCm);
  EXPECT_LT(deg(s.rmse(3)), 0.1);
  EXPECT_LT(deg(s.rmse(4)), 0.1);
  EXPECT_LT(deg(s.rmse(5)), 0.05);
}

TEST(HMarkerAccuracy, OccludedPlusClutterMeetsTheGoal) {
  const auto s = run(Condition::kOccluded, 60, 102);
  EXPECT_GE(s.detection_rate(), 0.95);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(s.rmse(c), 1.0 * kCm) << c;
  }
  for (int c = 3; c < 6; ++c) {
    EXPECT_LT(deg(s.rmse(c)), 0.5) << c;
  }
}

TEST(HMarkerAccuracy, HardConditionsMeetTheGoal) {
  const auto s = run(Condition::kHard, 60, 103);
  EXPECT_GE(s.detection_rate(), 0.95);
  EXPECT_LT(std::hypot(s.rmse(0), s.rmse(1)), 1.3 * kCm);
  EXPECT_LT(deg(s.rmse(3)), 0.4);
  EXPECT_LT(deg(s.rmse(4)), 0.4);
}

TEST(HMarkerAccuracy, MarkerFreeDecksGiveNoDetections) {
  const auto s = run(Condition::kMarkerFree, 200, 104);
  EXPECT_EQ(s.frames, 200);
  EXPECT_LE(s.detected, 0);  // goal < 0.5 %: not one in 200 frames
}

TEST(HMarkerAccuracy, CornersBaselineWorksOnCleanFrames) {
  HMarkerSettings st;
  st.mode = HMarkerMode::kCorners;
  const auto s = run(Condition::kClean, 30, 105, st);
  EXPECT_GE(s.detection_rate(), 0.9);
  EXPECT_LT(std::hypot(s.rmse(0), s.rmse(1)), 3 * kCm);
}

}  // namespace
}  // namespace deckhand::hmarker
