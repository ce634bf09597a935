// deckhand replay end to end with the H estimator (SPEC §5–§7): a rendered H-1 dump on
// cam-pelican goes through the estimator factory (target kind "h-marker") and comes out as pose
// rows that match the truth, identically on a rerun.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "evaluate.h"
#include "replay/replay_runner.h"
#include "scenarios.h"
#include "tests/support/files.h"

namespace deckhand::hmarker {
namespace {

namespace fs = std::filesystem;

const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/hmarker_replay_fixture";
constexpr int kFrames = 6;

Pose truth_at(int i) {
  Pose p;
  p.R = rotation_from_euler(
      {deg_to_rad(4.0 - i), deg_to_rad(-3.0 + 0.5 * i), deg_to_rad(20.0 + 3 * i)});
  p.p = p.R * Vec3(0.03 - 0.01 * i, -0.02 + 0.005 * i, -(1.4 + 0.15 * i));
  return p;
}

using deckhand::test::slurp;

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l, sep);) {
    v.push_back(l);
  }
  return v;
}

TEST(HMarkerReplay, FactoryRunsTheHEstimatorOnARenderedDump) {
  fs::create_directories(kDir);
  test::Scenes scenes(DECKHAND_SOURCE_DIR);
  {
    std::ofstream dump(kDir + "/h1.raw", std::ios::binary);
    std::ofstream ts(kDir + "/h1.raw.ts.csv");
    ts << "frame,t_ns\n";
    for (int i = 0; i < kFrames; ++i) {
      render::RenderRequest req;
      req.target_from_body = truth_at(i);
      req.seed = 40 + static_cast<std::uint64_t>(i);
      const std::vector<std::uint8_t> f = scenes.renderer[0]->render(req);
      dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
      ts << i << "," << 2'000'000'000 + 33'333'333 * static_cast<std::int64_t>(i) << "\n";
    }
  }
  replay::ReplayOptions o;
  o.dump_path = kDir + "/h1.raw";
  o.camera_path = std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-pelican.toml";
  o.target_path = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/h1.toml";
  o.out_path = kDir + "/out_a.csv";
  const replay::ReplaySummary a = replay::run_replay(o);
  o.out_path = kDir + "/out_b.csv";
  const replay::ReplaySummary b = replay::run_replay(o);
  ASSERT_FALSE(a.error) << a.error->text();
  EXPECT_EQ(a.estimator, "h-marker");
  EXPECT_EQ(a.frames_processed, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(a.frames_ok, static_cast<std::uint64_t>(kFrames));
  const std::string text = slurp(kDir + "/out_a.csv");
  EXPECT_EQ(text, slurp(kDir + "/out_b.csv"));
  const auto lines = split(text, '\n');
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames + 1));
  for (int i = 0; i < kFrames; ++i) {
    const auto f = split(lines[static_cast<std::size_t>(i + 1)], ',');
    ASSERT_GE(f.size(), 9u);
    EXPECT_EQ(f[0], std::to_string(i));
    EXPECT_EQ(f[2], "ok");
    const Pose t = truth_at(i);
    const EulerZyx e = euler_from_rotation(t.R);
    EXPECT_NEAR(std::stod(f[3]), t.p.x(), 0.01) << i;
    EXPECT_NEAR(std::stod(f[4]), t.p.y(), 0.01) << i;
    EXPECT_NEAR(std::stod(f[5]), t.p.z(), 0.01) << i;
    EXPECT_NEAR(std::stod(f[6]), rad_to_deg(e.roll_rad), 1.0) << i;
    EXPECT_NEAR(std::stod(f[7]), rad_to_deg(e.pitch_rad), 1.0) << i;
    EXPECT_NEAR(std::stod(f[8]), rad_to_deg(e.yaw_rad), 0.5) << i;
  }
}

}  // namespace
}  // namespace deckhand::hmarker
