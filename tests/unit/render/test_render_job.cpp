// The render job behind `deckhand render`: trajectory CSV parsing, the files it writes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/toml_reader.h"
#include "render/render_job.h"
#include "render_test_support.h"

namespace deckhand::render {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string error_of(const std::string& text) {
  try {
    parse_trajectory_csv(text, "t.csv");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Trajectory, ParsesRowsAndSkipsCommentsAndBlankLines) {
  const Trajectory t = parse_trajectory_csv(
      "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,extra\n"
      "# comment\n\n"
      "0,100,0.01,-0.02,-0.5,1,2,3,ignored\r\n"
      "2,200, 0.02 ,-0.02,-0.5,1,2,-177.5\n",
      "t.csv");
  ASSERT_EQ(t.samples.size(), 2u);
  EXPECT_EQ(t.samples[1].frame, 2u);
  EXPECT_EQ(t.samples[1].t_ns, 200);
  EXPECT_EQ(t.samples[1].x_m, 0.02);
  EXPECT_EQ(t.samples[1].yaw_deg, -177.5);
}

TEST(Trajectory, ErrorsNameTheLineAndColumn) {
  const std::string h = "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n";
  EXPECT_EQ(error_of(h + "0,0,0,0,-0.5,0,0,0\n1,10,0,0,-0.5,zero,0,0\n"),
            "t.csv:3: column roll_deg: 'zero' is not a finite number");
  EXPECT_EQ(error_of(h + "0,0,0,0,-0.5,0,0\n"), "t.csv:2: expected at least 8 columns, found 7");
  EXPECT_EQ(error_of(h + "5,0,0,0,-0.5,0,0,0\n5,10,0,0,-0.5,0,0,0\n"),
            "t.csv:3: frame 5 does not follow frame 5");
  EXPECT_EQ(error_of(h + "0,10,0,0,-0.5,0,0,0\n1,10,0,0,-0.5,0,0,0\n"),
            "t.csv:3: t_ns 10 is not after the previous 10");
  EXPECT_EQ(error_of(h + "-1,0,0,0,-0.5,0,0,0\n"),
            "t.csv:2: column frame: '-1' is not a non-negative integer");
  EXPECT_NE(error_of("frame,t,x_m\n").find("t.csv:1: header must start with"), std::string::npos);
  EXPECT_EQ(error_of(h), "t.csv:2: trajectory has a header but no rows");
  EXPECT_EQ(error_of(h + "0,0,0,0,nan,0,0,0\n"),
            "t.csv:2: column z_m: 'nan' is not a finite number");
}

TEST(Trajectory, PoseInterpolation) {
  const Trajectory t = parse_trajectory_csv(
      "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n0,0,0,0,-0.5,0,0,0\n"
      "1,1000,0.1,0,-0.5,0,0,10\n2,2000,0.1,0.2,-0.5,0,0,10\n",
      "t.csv");
  EXPECT_NEAR(trajectory_pose_at(t, 500).p.x(), 0.05, 1e-12);
  EXPECT_NEAR(trajectory_pose_at(t, 1500).p.y(), 0.1, 1e-12);
  EXPECT_NEAR(trajectory_pose_at(t, 2500).p.y(), 0.3, 1e-12);  // extrapolated
  EXPECT_NEAR(rad_to_deg(euler_from_rotation(trajectory_pose_at(t, 500).R).yaw_rad), 5.0, 1e-3);
}

class RenderJobFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(DECKHAND_BINARY_DIR) / "test-output" / "render_job" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  RenderJob job() const {
    RenderJob j;
    j.camera = test::reference_camera("cam-moire");
    j.target = test::reference_target("mt1");
    j.trajectory = parse_trajectory_csv(
        "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n"
        "0,0,0.000,0,-0.45,0,0,0\n1,33333333,0.004,0,-0.45,0,0,1\n"
        "2,66666667,0.008,0.002,-0.45,0.5,0,2\n",
        "t.csv");
    j.out_path = (dir_ / "mt1.yuyv").string();
    return j;
  }
  std::filesystem::path dir_;
};

TEST_F(RenderJobFiles, WritesTheDumpAndSidecars) {
  RenderJob j = job();
  j.motion_blur = true;
  const RenderJobSummary s = run_render_job(j);
  EXPECT_EQ(s.frames, 3u);
  const std::string dump = read_text(j.out_path);
  EXPECT_EQ(dump.size(), 3u * 640 * 480 * 2);
  EXPECT_NE(dump.substr(0, 614400), dump.substr(614400, 614400));
  EXPECT_EQ(read_text(j.out_path + ".ts.csv"), "frame,t_ns\n0,0\n1,33333333\n2,66666667\n");
  const std::string truth = read_text(j.out_path + ".truth.csv");
  EXPECT_EQ(truth.substr(0, truth.find('\n') + 1), truth_csv_header(j.target));
  // Frame 1 moved 4 mm in x over 33 ms: with an 8 ms exposure that is ~0.7 px of blur.
  std::istringstream rows(truth);
  std::string line;
  std::getline(rows, line);
  int n = 0;
  while (std::getline(rows, line)) {
    ++n;
    EXPECT_EQ(line.rfind(std::to_string(n - 1) + ",", 0), 0u) << line;
  }
  EXPECT_EQ(n, 3);
  EXPECT_NE(truth.find("0,0,0.000000,0.000000,-0.450000,0.000000,0.000000,0.000000,"),
            std::string::npos);
  // Same job, same bytes.
  const std::string first = dump;
  run_render_job(j);
  EXPECT_EQ(read_text(j.out_path), first);
  EXPECT_FALSE(std::filesystem::exists(j.out_path + ".partial"));
}

TEST_F(RenderJobFiles, AFailedJobLeavesTheOldOutputAlone) {
  RenderJob j = job();
  run_render_job(j);
  const std::string good = read_text(j.out_path);
  j.base.supersample = 99;  // rejected at the first frame
  EXPECT_THROW(run_render_job(j), std::invalid_argument);
  EXPECT_EQ(read_text(j.out_path), good);
  EXPECT_FALSE(std::filesystem::exists(j.out_path + ".partial"));
}

}  // namespace
}  // namespace deckhand::render
