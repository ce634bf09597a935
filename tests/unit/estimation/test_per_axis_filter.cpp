#include <gtest/gtest.h>

#include "core/alloc_counter.h"
#include "run_helpers.h"

namespace deckhand::est {
namespace {

using sim::Event;

EkfConfig baseline_config() {
  EkfConfig c;
  c.filter = FilterKind::kPerAxis;
  return c;
}

TEST(PerAxisFilter, FusedRmseBelowRawVision) {
  const EkfConfig c = baseline_config();
  sim::SimConfig s;
  s.seed = 31;
  StateEstimator est(c);
  ASSERT_EQ(est.kind(), FilterKind::kPerAxis);
  const sim::RunStats r = sim::run(est, sim::simulate(s, c), 2.0);
  const Vec3 fused = r.fused.rmse(), raw = r.raw_vision.rmse();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(fused(i), raw(i)) << "axis " << i;
  }
  EXPECT_LT(r.fused_yaw.rmse()(0), deg_to_rad(3.0));
}

TEST(PerAxisFilter, OutlierRejected) {
  const EkfConfig c = baseline_config();
  sim::SimConfig s;
  s.seed = 32;
  s.duration_s = 8.0;
  std::vector<Event> events = sim::simulate(s, c);
  std::size_t k = 0;
  for (Event& e : events) {
    if (e.kind == Event::Kind::kVision && ++k == 150) {
      e.vision.target_from_body.p(0) += 0.2;
    }
  }
  StateEstimator est(c);
  sim::run(est, events, 0.0);
  EXPECT_EQ(est.nav().counters.vision_rejected, 1u);
}

TEST(PerAxisFilter, NoAllocationPerStep) {
  const EkfConfig c = baseline_config();
  sim::SimConfig s;
  s.seed = 33;
  s.duration_s = 4.0;
  s.range_rate_hz = 20.0;
  const std::vector<Event> events = sim::simulate(s, c);
  StateEstimator est(c);
  AllocationScope scope;
  for (const Event& e : events) {
    switch (e.kind) {
      case Event::Kind::kImu: est.add_imu(e.imu); break;
      case Event::Kind::kVision: est.add_vision(e.vision); break;
      case Event::Kind::kRange: est.add_range(e.range); break;
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(est.nav().counters.range_accepted, 0u);
}

}  // namespace
}  // namespace deckhand::est
