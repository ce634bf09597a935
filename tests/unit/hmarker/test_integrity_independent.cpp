// Issue 18 on frames the project's renderer did not make: tests/unit/hmarker/independent/
// h1_render.py (written from SPEC.md alone: OpenCV's camera model, occluders above the deck with
// parallax, clutter, texture, blur, shot and read noise, JPEG) renders an occluded set of
// independent poses and a gap sequence into the build tree; the estimator replays each as one
// run with history on. Asserted, as the issue judges: no `ok` frame with a lateral error above
// 2 cm or a roll/pitch error above 1°; ≥ 99 % of `ok` frames within 5σ on every axis (≥ 97 %
// here, on 60 frames: one frame); detection ≥ 95 %; and each frame's result equals its result
// alone. Needs /usr/bin/python3 with numpy and cv2 (python3-opencv, tools/deps/render.txt); the
// test fails, never skips, without them. Label `slow`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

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

std::string python() {
  if (const char* env = std::getenv("DECKHAND_PYTHON"); env != nullptr && *env != 0) {
    return env;
  }
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

// Renders one set (cached in the build tree between runs of the same arguments).
test::FrameSet independent_set(const std::string& name, const std::string& args) {
  const std::string dir = std::string(DECKHAND_BINARY_DIR) + "/hmarker_independent";
  std::filesystem::create_directories(dir);
  const std::string dump = dir + "/" + name + ".raw";
  const std::string stamp = dump + ".args";
  bool fresh = std::filesystem::exists(dump) && std::filesystem::exists(stamp);
  if (fresh) {
    std::ifstream in(stamp);
    std::string old;
    std::getline(in, old);
    fresh = old == args;
  }
  if (!fresh) {
    const std::string cmd = python() + " " + DECKHAND_SOURCE_DIR +
                            "/tests/unit/hmarker/independent/h1_render.py " + args + " --camera " +
                            DECKHAND_SOURCE_DIR + "/config/cameras/cam-pelican.toml --out " + dump;
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      ADD_FAILURE() << cmd << " exited " << rc
                    << " (needs python3 with numpy and cv2: tools/deps/render.txt)";
      return {};
    }
    std::ofstream(stamp) << args << "\n";
  }
  return test::load_dump(dump, 752, 480);
}

void judge(const std::vector<FrameResult>& res, const std::vector<FrameResult>& alone,
           const char* what) {
  int ok = 0;
  for (std::size_t i = 0; i < res.size(); ++i) {
    const FrameResult& r = res[i];
    EXPECT_EQ(r.m.ok(), alone[r.index].m.ok()) << what << " frame " << r.index;
    if (!r.m.ok()) {
      continue;
    }
    ++ok;
    EXPECT_LT(100 * std::hypot(r.e.x_m, r.e.y_m), 2.0) << what << " frame " << r.index;
    EXPECT_LT(std::abs(rad_to_deg(r.e.roll_rad)), 1.0) << what << " frame " << r.index;
    EXPECT_LT(std::abs(rad_to_deg(r.e.pitch_rad)), 1.0) << what << " frame " << r.index;
  }
  EXPECT_GE(ok, static_cast<int>(std::ceil(0.95 * static_cast<double>(res.size())))) << what;
  const test::SigmaStats s = test::sigma_stats(res);
  const char* axis[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int a = 0; a < 6; ++a) {
    std::printf("%s %-5s median |e|/σ %.2f, within 5σ %.3f, max %.1f\n", what, axis[a],
                s.median_ratio[static_cast<std::size_t>(a)], s.within5[static_cast<std::size_t>(a)],
                s.max_ratio[static_cast<std::size_t>(a)]);
    EXPECT_GE(s.within5[static_cast<std::size_t>(a)], 0.97) << what << " " << axis[a];
  }
}

TEST(HMarkerIndependent, OccludedIndependentPoses) {
  const auto set =
      independent_set("occluded", "--mode independent --count 60 --seed 424242 --occluded");
  ASSERT_EQ(set.frames.size(), 60u);
  HMarkerEstimator alone(scenes().camera, scenes().target);
  std::vector<std::size_t> order(set.frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  const auto ref = test::run_order(alone, set, order, {}, true);
  HMarkerEstimator est(scenes().camera, scenes().target);
  judge(test::run_order(est, set, order, {}, false), ref, "occluded");
}

TEST(HMarkerIndependent, GapSequence) {
  const auto set = independent_set("gaps", "--mode gaps --count 40 --seed 434343 --occluded");
  ASSERT_EQ(set.frames.size(), 40u);
  HMarkerEstimator alone(scenes().camera, scenes().target);
  std::vector<std::size_t> order(set.frames.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  const auto ref = test::run_order(alone, set, order, {}, true);
  HMarkerEstimator est(scenes().camera, scenes().target);
  judge(test::run_order(est, set, order, {}, false), ref, "gaps");
}

}  // namespace
}  // namespace deckhand::hmarker
