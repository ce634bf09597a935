// NEES and NIS over 50 seeded runs (Bar-Shalom's consistency tests) and the accuracy table.
#include <gtest/gtest.h>

#include <cstdio>

#include "estimation/chi_square.h"
#include "estimation/delayed_fusion.h"
#include "estimation/error_state_ekf.h"
#include "run_helpers.h"

namespace deckhand::est {
namespace {

using sim::Event;
constexpr int kRuns = 50;

TEST(Consistency, NeesAndNisInside95PercentBoundsOver50Runs) {
  const EkfConfig c;
  sim::SimConfig s;
  s.duration_s = 12.0;
  const int dof_nees = 9;  // position, velocity, attitude
  const std::int64_t t_eval = sim::to_ns(2.0);
  const int eval_every = 20;  // 10 Hz
  std::vector<double> nees_sum, nis_sum;
  for (int run = 0; run < kRuns; ++run) {
    s.seed = 1000 + static_cast<std::uint64_t>(run);
    const std::vector<Event> events = sim::simulate(s, c);
    DelayedFusion<ErrorStateEkf> fusion(ErrorStateEkf(c), c.history_slots());
    StateEstimator helper(c);  // only for to_sample
    std::size_t n_eval = 0, imu_k = 0, n_vis = 0;
    std::uint32_t accepted = 0;
    for (const Event& e : events) {
      if (e.kind == Event::Kind::kImu) {
        fusion.add_imu(e.imu);
        const ErrorStateEkf::State& st = fusion.latest();
        if (e.truth.t_ns >= t_eval && (imu_k++ % eval_every) == 0) {
          ASSERT_TRUE(st.initialised);
          Vec<9> err;
          err.segment<3>(0) = e.truth.p - st.p;
          err.segment<3>(3) = e.truth.v - st.v;
          err.segment<3>(6) = sim::attitude_error(st.q.rotation(), e.truth.R);
          const Mat<9, 9> P = st.P.topLeftCorner<9, 9>();
          Mat<9, 9> Pi;
          ASSERT_TRUE(invert_spd<9>(P, Pi));
          const double nees = dot<9>(err, mul<9, 9, 1>(Pi, err));
          if (nees_sum.size() <= n_eval) {
            nees_sum.push_back(0.0);
          }
          nees_sum[n_eval++] += nees;
        }
        // A vision update accepted on this step has its NIS recorded.
        if (st.counters.vision_accepted > accepted && e.truth.t_ns >= t_eval) {
          accepted = st.counters.vision_accepted;
          if (nis_sum.size() <= n_vis) {
            nis_sum.push_back(0.0);
          }
          nis_sum[n_vis++] += st.counters.last_vision_nis;
        }
        accepted = st.counters.vision_accepted;
      } else if (e.kind == Event::Kind::kVision) {
        VisionSample v;
        ASSERT_TRUE(helper.to_sample(e.vision, v));
        fusion.add_vision(v);
      }
    }
  }
  // Averaged over N runs, N·mean ~ χ²(N·dof): the two-sided 95 % interval for the mean.
  auto bounds = [](int dof) {
    return std::pair(chi_square_quantile(0.025, kRuns * dof) / kRuns,
                     chi_square_quantile(0.975, kRuns * dof) / kRuns);
  };
  auto check = [&](const std::vector<double>& sums, int dof, const char* name) {
    const auto [lo, hi] = bounds(dof);
    std::size_t inside = 0;
    double mean = 0.0;
    for (double v : sums) {
      const double m = v / kRuns;
      inside += (m >= lo && m <= hi) ? 1 : 0;
      mean += m;
    }
    mean /= static_cast<double>(sums.size());
    const double fraction = static_cast<double>(inside) / static_cast<double>(sums.size());
    std::printf("%s: %zu samples, mean %.3f (dof %d), 95%% bounds [%.3f, %.3f], inside %.1f%%\n",
                name, sums.size(), mean, dof, lo, hi, 100.0 * fraction);
    EXPECT_GT(fraction, 0.90) << name;
    EXPECT_GT(mean, lo) << name;
    EXPECT_LT(mean, hi) << name;
  };
  ASSERT_GT(nees_sum.size(), 50u);
  ASSERT_GT(nis_sum.size(), 50u);
  check(nees_sum, dof_nees, "NEES");
  // NIS is recorded only for accepted (non-gated) updates; the 99.9 % gate trims the tail.
  check(nis_sum, 3, "NIS");
}

// The accuracy table of docs/accuracy.md: position RMSE over 50 runs, both filters, against
// the raw vision poses (at their capture time) and the newest raw pose available "now".
TEST(Consistency, AccuracyTableBothFilters) {
  sim::SimConfig s;
  s.duration_s = 12.0;
  for (FilterKind kind : {FilterKind::kErrorState, FilterKind::kPerAxis}) {
    EkfConfig c;
    c.filter = kind;
    sim::ErrorStats fused, raw;
    for (int run = 0; run < kRuns; ++run) {
      s.seed = 2000 + static_cast<std::uint64_t>(run);
      StateEstimator est(c);
      const sim::RunStats r = sim::run(est, sim::simulate(s, c), 2.0);
      fused.sum_sq += r.fused.sum_sq;
      fused.n += r.fused.n;
      raw.sum_sq += r.raw_vision.sum_sq;
      raw.n += r.raw_vision.n;
    }
    const Vec3 f = fused.rmse() * 1000.0, v = raw.rmse() * 1000.0;
    std::printf(
        "accuracy %-11s fused RMSE x %.2f y %.2f z %.2f mm | raw vision x %.2f y %.2f z "
        "%.2f mm\n",
        to_string(kind), f(0), f(1), f(2), v(0), v(1), v(2));
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(f(i), v(i)) << to_string(kind) << " axis " << i;
    }
  }
}

}  // namespace
}  // namespace deckhand::est
