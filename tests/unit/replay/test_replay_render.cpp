// deckhand replay end to end on a rendered dump (SPEC §5–§7): poses against the truth, byte-
// identical reruns, a golden digest that every architecture must reproduce, and bad input that
// keeps every frame before the fault. Leaves the dump in DECKHAND_BINARY_DIR/replay_fixture for
// the command-line test (tests/unit/replay/replay_cli.cmake).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "replay/replay_runner.h"
#include "tests/support/files.h"
#include "tests/unit/moire/moire_scenes.h"

namespace deckhand::replay {
namespace {

namespace fs = std::filesystem;
using moire::test::pose_from;

const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/replay_fixture";
const std::string kCamera = std::string(DECKHAND_SOURCE_DIR) + "/config/cameras/cam-moire.toml";
const std::string kTarget = std::string(DECKHAND_SOURCE_DIR) + "/config/targets/mt1.toml";
constexpr int kFrames = 8;

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char b : bytes) {
    h = (h ^ b) * 1099511628211ull;
  }
  return h;
}

using deckhand::test::slurp;

Pose truth_at(int i) {
  return pose_from(0.01 * i - 0.03, 0.004 * i, -0.55 + 0.01 * i, 2.0 + 0.5 * i, -1.5, 80.0 + 2 * i);
}

// Frames 0..7 with sequence numbers 0,1,2,4,5,... (frame 3 was dropped by the "camera").
std::uint64_t sequence_number(int i) {
  return static_cast<std::uint64_t>(i < 3 ? i : i + 1);
}

class ReplayRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::create_directories(kDir);
    const CameraFile cam = moire::test::cam_moire(PixelFormat::kYuyv);
    const TargetFile tf = moire::test::mt1();
    render::Renderer r(cam, tf);
    std::ofstream dump(kDir + "/seq.raw", std::ios::binary);
    std::ofstream ts(kDir + "/seq.raw.ts.csv");
    std::ofstream imu(kDir + "/seq.raw.imu.csv");
    ts << "frame,t_ns\n";
    imu << "t_ns,gx,gy,gz,ax,ay,az\n";
    std::string all;
    for (int i = 0; i < kFrames; ++i) {
      render::RenderRequest req;
      req.target_from_body = truth_at(i);
      req.seed = 500 + static_cast<std::uint64_t>(i);
      req.moire.lights = render::random_light_appearance(9, 1.2e-3, 0.3);
      const std::vector<std::uint8_t> f = r.render(req);
      dump.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
      all.append(reinterpret_cast<const char*>(f.data()), f.size());
      ts << sequence_number(i) << ","
         << 1'000'000'000 + 33'333'333 * static_cast<std::int64_t>(sequence_number(i)) << "\n";
    }
    for (int k = 0; k < 100; ++k) {
      imu << 990'000'000 + 5'000'000 * k << ",0.01,-0.02,0.005,0.1,-0.05,-9.81\n";
    }
    dump_digest_ = fnv1a(all);
  }
  static std::uint64_t dump_digest_;

  ReplayOptions options(const std::string& dump, const std::string& out) {
    ReplayOptions o;
    o.dump_path = dump;
    o.camera_path = kCamera;
    o.target_path = kTarget;
    o.out_path = out;
    return o;
  }
};
std::uint64_t ReplayRender::dump_digest_ = 0;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) {
    v.push_back(l);
  }
  return v;
}

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) {
    v.push_back(f);
  }
  if (!line.empty() && line.back() == ',') {
    v.emplace_back();
  }
  return v;
}

TEST_F(ReplayRender, PosesMatchTheTruthAndRerunsAreByteIdentical) {
  const ReplaySummary a = run_replay(options(kDir + "/seq.raw", kDir + "/out_a.csv"));
  const ReplaySummary b = run_replay(options(kDir + "/seq.raw", kDir + "/out_b.csv"));
  ASSERT_FALSE(a.error) << a.error->text();
  EXPECT_EQ(a.frames_processed, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(a.frames_ok, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(a.imu_samples, 100u);
  EXPECT_NEAR(a.imu_rate_hz, 200.0, 1e-6);
  const std::string text = slurp(kDir + "/out_a.csv");
  EXPECT_EQ(text, slurp(kDir + "/out_b.csv"));
  const auto lines = lines_of(text);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames + 1));
  EXPECT_EQ(lines[0].rfind("frame,t_ns,status,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,", 0), 0u);
  for (int i = 0; i < kFrames; ++i) {
    const auto f = fields_of(lines[static_cast<std::size_t>(i + 1)]);
    ASSERT_GE(f.size(), 9u);
    EXPECT_EQ(f[0], std::to_string(sequence_number(i)));  // gaps in .ts.csv survive
    EXPECT_EQ(f[2], "ok");
    const Pose t = truth_at(i);
    const EulerZyx e = euler_from_rotation(t.R);
    EXPECT_NEAR(std::stod(f[3]), t.p.x(), 0.002);
    EXPECT_NEAR(std::stod(f[4]), t.p.y(), 0.002);
    EXPECT_NEAR(std::stod(f[5]), t.p.z(), 0.004);
    EXPECT_NEAR(std::stod(f[6]), rad_to_deg(e.roll_rad), 0.1);
    EXPECT_NEAR(std::stod(f[7]), rad_to_deg(e.pitch_rad), 0.1);
    EXPECT_NEAR(std::stod(f[8]), rad_to_deg(e.yaw_rad), 0.5);
  }
}

// The same bytes on every architecture: the renderer promises the dump, replay the CSV. A
// change of either digest on one flavour only is a determinism bug; a deliberate change of the
// estimator updates kCsvDigest (printed on failure); a deliberate renderer change updates both
// (last: whole-pixel shading of interiors, wip/render).
TEST_F(ReplayRender, GoldenDigestOnEveryArchitecture) {
  const ReplaySummary s = run_replay(options(kDir + "/seq.raw", kDir + "/out_golden.csv"));
  ASSERT_FALSE(s.error);
  const std::uint64_t csv = fnv1a(slurp(kDir + "/out_golden.csv"));
  std::printf("dump digest %016llx, csv digest %016llx\n",
              static_cast<unsigned long long>(dump_digest_), static_cast<unsigned long long>(csv));
  constexpr std::uint64_t kDumpDigest = 0x75dde698ce6291b2ull;
  constexpr std::uint64_t kCsvDigest = 0xe3410bec5381df11ull;
  ASSERT_EQ(dump_digest_, kDumpDigest) << "the renderer's frames differ on this build";
  EXPECT_EQ(csv, kCsvDigest) << "replay output differs on this build";
}

TEST_F(ReplayRender, TruncatedDumpKeepsEveryCompleteFrame) {
  const std::string raw = slurp(kDir + "/seq.raw");
  const std::string path = kDir + "/cut.raw";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(raw.data(), static_cast<std::streamsize>(raw.size() / kFrames * 3 + 1000));
  }
  const ReplaySummary s = run_replay(options(path, kDir + "/cut.csv"));
  ASSERT_TRUE(s.error);
  EXPECT_EQ(s.error->text(), path +
                                 ": byte offset 1843200: truncated frame 3: 1000 of 614400 bytes "
                                 "(wrong --size or --pixel-format, or a cut-off dump?)");
  EXPECT_EQ(s.frames_processed, 3u);
  EXPECT_EQ(lines_of(slurp(kDir + "/cut.csv")).size(), 4u);  // header + the 3 good frames
}

TEST_F(ReplayRender, BadTimestampLineStopsThereAndNamesIt) {
  const std::string path = kDir + "/badts.raw";
  fs::copy_file(kDir + "/seq.raw", path, fs::copy_options::overwrite_existing);
  {
    std::ofstream ts(path + ".ts.csv");
    ts << "frame,t_ns\n0,100\n1,200\n2,300\n3,banana\n4,500\n";
  }
  const ReplaySummary s = run_replay(options(path, kDir + "/badts.csv"));
  ASSERT_TRUE(s.error);
  EXPECT_EQ(s.error->text(), path + ".ts.csv:5: t_ns 'banana' is not an integer (nanoseconds)");
  EXPECT_EQ(s.frames_processed, 3u);
  const auto lines = lines_of(slurp(kDir + "/badts.csv"));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[3].rfind("2,300,ok,", 0), 0u);
}

TEST_F(ReplayRender, BadImuLineStopsAtTheFirstFrameItWouldFeed) {
  const std::string path = kDir + "/badimu.raw";
  fs::copy_file(kDir + "/seq.raw", path, fs::copy_options::overwrite_existing);
  {
    std::ofstream imu(path + ".imu.csv");
    imu << "t_ns,gx,gy,gz,ax,ay,az\n";
    for (int k = 0; k < 6; ++k) {
      imu << 20'000'000 * k << ",0,0,0,0,0,-9.8\n";
    }
    imu << "120000000,0,0,0,0,0,-98100\n";  // mm/s² by mistake
  }
  const ReplaySummary s = run_replay(options(path, kDir + "/badimu.csv"));
  ASSERT_TRUE(s.error);
  EXPECT_EQ(s.error->line, 8);
  EXPECT_NE(s.error->text().find("az = -98100 is beyond ±400 m/s²"), std::string::npos);
  // Frames at 0, 33, 67, 100 ms are covered by the good samples (up to 100 ms).
  EXPECT_EQ(s.frames_processed, 4u);
}

TEST_F(ReplayRender, WrongSizeOverrideIsAOneLineError) {
  ReplayOptions o = options(kDir + "/seq.raw", kDir + "/size.csv");
  o.size = std::make_pair(641, 480);
  const ReplaySummary s = run_replay(o);
  ASSERT_TRUE(s.error);
  EXPECT_NE(s.error->text().find("byte offset"), std::string::npos) << s.error->text();
  EXPECT_EQ(s.error->text().find('\n'), std::string::npos);
}

TEST_F(ReplayRender, ConfigSelectsTheLightsOnlyBaseline) {
  const std::string cfg = kDir + "/lights_only.toml";
  {
    std::ofstream f(cfg);
    f << "[moire]\nmode = \"lights-only\"\n";
  }
  ReplayOptions o = options(kDir + "/seq.raw", kDir + "/lights_only.csv");
  o.config_path = cfg;
  const ReplaySummary s = run_replay(o);
  ASSERT_FALSE(s.error);
  EXPECT_EQ(s.frames_ok, static_cast<std::uint64_t>(kFrames));
  const auto lines = lines_of(slurp(kDir + "/lights_only.csv"));
  const auto header = fields_of(lines[0]);
  const auto row = fields_of(lines[1]);
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "phase_fx_rad") {
      EXPECT_EQ(row[i], "");  // no fringe stage in the baseline
    }
  }
  {
    std::ofstream f(cfg);
    f << "[moire]\nmode = \"moire\"\nlines_per_windw = 4\n";
  }
  try {
    run_replay(o);
    FAIL() << "typo accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lines_per_windw"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deckhand::replay
