// `deckhand replay --depth` (issue 11, docs/tof.md): the range camera's dump beside the main
// one, replayed in capture-time order; the deck planes against the truth, the region taken from
// the H while it is seen and from the window once it is not, byte-identical reruns, and bad depth
// input that names the file and byte offset and keeps every plane before it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "replay/replay_runner.h"
#include "tests/support/files.h"
#include "tests/unit/tof/deck_dump.h"

namespace deckhand::replay {
namespace {

namespace fs = std::filesystem;
const std::string kDir = std::string(DECKHAND_BINARY_DIR) + "/replay_depth_fixture";
constexpr int kFrames = 28;

using deckhand::test::slurp;

std::vector<std::vector<std::string>> rows_of(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) {
      cells.push_back(c);
    }
    if (!line.empty() && line.back() == ',') {
      cells.emplace_back();
    }
    rows.push_back(cells);
  }
  return rows;
}

ReplayOptions options(const std::string& dump, const std::string& out) {
  ReplayOptions o;
  o.dump_path = dump;
  o.camera_path = tof::test::kPelican;
  o.target_path = tof::test::kH1;
  o.out_path = out;
  o.depth_path = dump + ".depth";
  o.depth_camera_path = tof::test::kPmd;
  return o;
}

// From 1.6 m (the H in view: the region around it) down to 0.18 m (the H fills more than the
// view from about 0.4 m down: lost, the centred window).
TEST(ReplayDepth, DeckPlanesBesideThePoses) {
  const std::string dump = tof::test::deck_dump(kDir, "descent.raw", kFrames, 1.6, 0.18);
  const ReplayOptions o = options(dump, kDir + "/descent.csv");
  const ReplaySummary s = run_replay(o);
  ASSERT_FALSE(s.error) << s.error->text();
  ASSERT_TRUE(s.deck);
  const DeckReplaySummary& d = *s.deck;
  EXPECT_EQ(d.out_path, kDir + "/descent.deck.csv");  // the default --deck-out
  EXPECT_EQ(d.frames_in_dump, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(d.frames_processed, static_cast<std::uint64_t>(kFrames));
  EXPECT_TRUE(d.timestamps_from_file);
  EXPECT_EQ(d.format, "Y16");
  EXPECT_GE(d.planes_ok, static_cast<std::uint64_t>(kFrames - 2));
  // The H is seen high up, so the region comes from it there; low down it is not.
  EXPECT_GT(d.roi_from_marker, 2u);
  EXPECT_LT(d.roi_from_marker, static_cast<std::uint64_t>(kFrames));
  EXPECT_GT(s.frames_ok, 2u);
  EXPECT_LT(s.frames_ok, static_cast<std::uint64_t>(kFrames));
  // Against the truth (the body relative to the deck): the goal of issue 11.
  EXPECT_EQ(d.compared, d.planes_ok);
  EXPECT_LT(d.rmse_roll_deg, 1.0);
  EXPECT_LT(d.rmse_pitch_deg, 1.0);
  EXPECT_LT(d.rmse_height_m, 0.01);

  const std::string csv = slurp(d.out_path);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,t_ns,status,roi,range_m,height_m,roll_deg,pitch_deg,sigma_height_m,"
            "sigma_roll_deg,sigma_pitch_deg,valid_points,inliers,rms_m");
  const auto rows = rows_of(csv);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 14u) << i;
    EXPECT_EQ(rows[i][0], std::to_string(i));
    EXPECT_EQ(rows[i][1],
              std::to_string(2'000'000'000LL + 33'333'333LL * static_cast<long long>(i)));
    EXPECT_TRUE(rows[i][3] == "marker" || rows[i][3] == "window") << rows[i][3];
    if (rows[i][2] == "ok") {
      EXPECT_FALSE(rows[i][5].empty());
    } else {
      EXPECT_TRUE(rows[i][5].empty());
    }
  }
  EXPECT_EQ(rows.front()[3], "marker");  // 1.6 m: the H is in view
  EXPECT_EQ(rows.back()[3], "window");   // 0.18 m: it is not

  // The same input, the same bytes.
  ReplayOptions again = o;
  again.out_path = kDir + "/descent2.csv";
  const ReplaySummary s2 = run_replay(again);
  ASSERT_TRUE(s2.deck);
  EXPECT_EQ(slurp(s2.deck->out_path), csv);

  const std::string text = format_summary(s, o.out_path);
  EXPECT_NE(text.find("deck: 28 of 28 depth frames (165x120 Y16)"), std::string::npos) << text;
  EXPECT_NE(text.find("deck vs truth"), std::string::npos) << text;
}

TEST(ReplayDepth, ACutDepthDumpKeepsThePlanesBeforeIt) {
  const std::string dump = tof::test::deck_dump(kDir, "descent.raw", kFrames, 1.6, 0.18);
  const std::string cut = kDir + "/cut.raw";
  fs::copy_file(dump, cut, fs::copy_options::overwrite_existing);
  fs::copy_file(dump + ".ts.csv", cut + ".ts.csv", fs::copy_options::overwrite_existing);
  const std::string depth = slurp(dump + ".depth");
  const std::size_t frame = 165 * 120 * 2;
  {
    std::ofstream out(cut + ".depth", std::ios::binary);
    out.write(depth.data(), static_cast<std::streamsize>(5 * frame + 100));
  }
  fs::copy_file(dump + ".depth.ts.csv", cut + ".depth.ts.csv",
                fs::copy_options::overwrite_existing);
  ReplayOptions o = options(cut, kDir + "/cut.csv");
  const ReplaySummary s = run_replay(o);
  ASSERT_TRUE(s.error);
  const std::string why = s.error->text();
  EXPECT_NE(why.find(cut + ".depth"), std::string::npos) << why;
  EXPECT_NE(why.find("byte offset " + std::to_string(5 * frame)), std::string::npos) << why;
  EXPECT_EQ(s.frames_processed, static_cast<std::uint64_t>(kFrames));  // the poses all stand
  ASSERT_TRUE(s.deck);
  EXPECT_EQ(s.deck->frames_processed, 5u);
  EXPECT_EQ(rows_of(slurp(kDir + "/cut.deck.csv")).size(), 5u);
}

TEST(ReplayDepth, OptionsThatDoNotGoTogether) {
  const std::string dump = tof::test::deck_dump(kDir, "descent.raw", kFrames, 1.6, 0.18);
  ReplayOptions o = options(dump, kDir + "/bad.csv");
  o.loops = 3;
  EXPECT_THROW(run_replay(o), std::invalid_argument);
  o = options(dump, kDir + "/bad.csv");
  o.depth_camera_path.clear();
  EXPECT_THROW(run_replay(o), std::invalid_argument);
  o = options(dump, kDir + "/bad.csv");
  o.depth_camera_path = tof::test::kPelican;  // a main camera's file: no [depth], wrong format
  EXPECT_THROW(run_replay(o), ConfigError);
  EXPECT_EQ(default_deck_out("a/poses.csv"), "a/poses.deck.csv");
  EXPECT_EQ(default_deck_out("poses"), "poses.deck.csv");
}

}  // namespace
}  // namespace deckhand::replay
