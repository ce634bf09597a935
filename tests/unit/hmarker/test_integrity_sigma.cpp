// (c) of issue 18: the reported σ of the H marker is honest, per axis and altitude band, on
// renderer sweeps held out from the calibration (docs/hmarker.md, "Integrity": the σ model was
// fitted on seeds 3001–3003; these are 1811–1812), replayed shuffled with history on. The check
// itself must be able to fail: it rejects the same poses with σ doubled or halved.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dump_eval.h"
#include "scenarios.h"
#include "vision/hmarker/hmarker_estimator.h"

namespace deckhand::hmarker {
namespace {

using test::FrameResult;

test::Scenes& scenes() {
  static test::Scenes s(DECKHAND_SOURCE_DIR);
  return s;
}

constexpr double kBandEdges[] = {1.0, 1.5, 2.0, 2.7};  // distance along the camera axis, m
constexpr int kBands = 3;
const char* const kAxis[6] = {"x", "y", "z", "roll", "pitch", "yaw"};

struct Verdict {
  bool ok = true;
  std::string why;
};

// Issue 18's promise on one sample: median |error|/σ within [0.4, 1.0] per axis over all frames,
// and per axis and band within the same window widened by one standard error of a sample median
// (a band holds 60–80 frames: for |N(0, s)| the median's standard error is 1.17 m / √n, ±0.06 at
// the bounds); at least 99 % of the errors within 5σ per axis (97.5 % per band).
Verdict judge(const std::vector<FrameResult>& r, double scale) {
  Verdict v;
  std::array<std::vector<FrameResult>, kBands> band;
  for (const FrameResult& f : r) {
    if (!f.m.ok()) {
      continue;
    }
    const double d = -f.m.target_from_body.p.z();
    for (int b = 0; b < kBands; ++b) {
      if (d >= kBandEdges[b] && d < kBandEdges[b + 1]) {
        band[static_cast<std::size_t>(b)].push_back(f);
      }
    }
  }
  const test::SigmaStats all = test::sigma_stats(r, scale);
  for (int a = 0; a < 6; ++a) {
    const double med = all.median_ratio[static_cast<std::size_t>(a)];
    if (med < 0.4 || med > 1.0) {
      v.ok = false;
      v.why += std::string(kAxis[a]) + ": median " + std::to_string(med) + " over all; ";
    }
    if (all.within5[static_cast<std::size_t>(a)] < 0.99) {
      v.ok = false;
      v.why += std::string(kAxis[a]) + ": " +
               std::to_string(all.within5[static_cast<std::size_t>(a)]) + " within 5σ; ";
    }
  }
  for (int b = 0; b < kBands; ++b) {
    const auto& fb = band[static_cast<std::size_t>(b)];
    if (fb.size() < 20) {
      v.ok = false;
      v.why += "band " + std::to_string(b) + ": only " + std::to_string(fb.size()) + " frames; ";
      continue;
    }
    const test::SigmaStats s = test::sigma_stats(fb, scale);
    for (int a = 0; a < 6; ++a) {
      const double med = s.median_ratio[static_cast<std::size_t>(a)];
      const double w5 = s.within5[static_cast<std::size_t>(a)];
      const double se = 1.17 / std::sqrt(static_cast<double>(fb.size()));
      if (med < 0.4 * (1 - se) || med > 1.0 * (1 + se) || w5 < 0.975) {
        v.ok = false;
        v.why += "band " + std::to_string(b) + " " + kAxis[a] + ": median " + std::to_string(med) +
                 ", " + std::to_string(w5) + " within 5σ; ";
      }
    }
  }
  return v;
}

std::vector<FrameResult> held_out_run() {
  test::FrameSet set;
  set.width = 752;
  set.height = 480;
  for (const auto& [c, seed] : {std::pair{test::Condition::kClean, 1811ull},
                                std::pair{test::Condition::kOccluded, 1812ull}}) {
    const auto seq = test::make_sequence(c, 120, seed, scenes().target, scenes().camera.model);
    for (const auto& f : seq) {
      set.frames.push_back(scenes().render(f));
      set.t_ns.push_back(static_cast<std::int64_t>(set.t_ns.size()) * 50'000'000);
      set.truth.push_back(f.request.target_from_body);
    }
  }
  HMarkerEstimator est(scenes().camera, scenes().target);
  // Each condition in order (the tracking path), then the whole set shuffled (first frames).
  std::vector<std::size_t> order(set.frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  auto r = test::run_order(est, set, order, {}, false);
  HMarkerEstimator est2(scenes().camera, scenes().target);
  const auto s =
      test::run_order(est2, set, test::shuffled(set.frames.size(), 1813), set.t_ns, false);
  r.insert(r.end(), s.begin(), s.end());
  return r;
}

TEST(HMarkerSigma, HonestPerAxisAndBandAndTheCheckCanFail) {
  const auto r = held_out_run();
  int ok = 0;
  for (const auto& f : r) {
    ok += f.m.ok();
  }
  EXPECT_GE(ok, static_cast<int>(0.97 * static_cast<double>(r.size())));
  const test::SigmaStats s = test::sigma_stats(r);
  for (int a = 0; a < 6; ++a) {
    std::printf("%-5s median |e|/σ %.2f, within 5σ %.4f, max %.1f\n", kAxis[a],
                s.median_ratio[static_cast<std::size_t>(a)], s.within5[static_cast<std::size_t>(a)],
                s.max_ratio[static_cast<std::size_t>(a)]);
  }
  const Verdict honest = judge(r, 1.0);
  EXPECT_TRUE(honest.ok) << honest.why;
  EXPECT_FALSE(judge(r, 2.0).ok) << "σ twice too large passes the check";
  EXPECT_FALSE(judge(r, 0.5).ok) << "σ twice too small passes the check";
}

}  // namespace
}  // namespace deckhand::hmarker
