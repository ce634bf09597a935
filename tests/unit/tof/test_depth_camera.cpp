// Depth camera files: the bundled one reads back as written; errors name the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/tof/tof_scenes.h"

namespace deckhand {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

const char* kBase =
    "name = \"t\"\nwidth_px = 32\nheight_px = 24\npixel_format = \"Z16\"\n"
    "[intrinsics]\nfx_px = 40.0\nfy_px = 40.0\ncx_px = 15.5\ncy_px = 11.5\n";

TEST(DepthCamera, BundledPmd) {
  const DepthCamera c = tof::test::pmd();
  EXPECT_EQ(c.model.width(), 165);
  EXPECT_EQ(c.model.height(), 120);
  EXPECT_EQ(c.format, DepthFormat::kY16);
  EXPECT_EQ(c.kind, DepthKind::kRadial);
  EXPECT_DOUBLE_EQ(c.scale_m, 0.0001);
  EXPECT_DOUBLE_EQ(c.model.intrinsics().fx, 226.7);
  EXPECT_NEAR(c.noise_sigma_m(2.0), 0.010, 1e-12);
  EXPECT_DOUBLE_EQ(c.main_from_depth.p.x(), 0.04);
  EXPECT_TRUE(c.main_from_depth.R.isApprox(Mat3::Identity()));
  EXPECT_EQ(c.frame_bytes(), 165u * 120u * 2u);
}

TEST(DepthCamera, FullExtrinsic) {
  const std::string path =
      write_temp("dh_depth_extrinsic.toml",
                 std::string(kBase) +
                     "[depth]\nscale_m = 0.001\n[extrinsic]\nrotation_rpy_deg = [1.0, -2.0, 90.0]\n"
                     "translation_m = [0.01, 0.02, -0.03]\n");
  const DepthCamera c = load_depth_camera_file(path);
  EXPECT_EQ(c.kind, DepthKind::kZ);
  const EulerZyx e = euler_from_rotation(c.main_from_depth.R);
  EXPECT_NEAR(rad_to_deg(e.roll_rad), 1.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(e.pitch_rad), -2.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(e.yaw_rad), 90.0, 1e-9);
  EXPECT_TRUE(c.main_from_depth.p.isApprox(Vec3(0.01, 0.02, -0.03)));
}

void expect_error(const std::string& name, const std::string& text, const std::string& needle) {
  const std::string path = write_temp(name, text);
  try {
    (void)load_depth_camera_file(path);
    ADD_FAILURE() << "no error for " << name;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(DepthCamera, Errors) {
  expect_error("dh_depth_fmt.toml",
               "name = \"t\"\nwidth_px = 32\nheight_px = 24\npixel_format = \"GREY\"\n", "Z16");
  expect_error("dh_depth_nodepth.toml", kBase, "depth");
  expect_error(
      "dh_depth_range.toml",
      std::string(kBase) + "[depth]\nscale_m = 0.001\nmin_range_m = 2.0\nmax_range_m = 1.0\n",
      "max_range_m");
  expect_error("dh_depth_kind.toml",
               std::string(kBase) + "[depth]\nscale_m = 0.001\nkind = \"x\"\n", "radial");
  expect_error("dh_depth_typo.toml", std::string(kBase) + "[depth]\nscale_m = 0.001\nscal = 1\n",
               "scal");
  expect_error(
      "dh_depth_rpy.toml",
      std::string(kBase) + "[depth]\nscale_m = 0.001\n[extrinsic]\nrotation_rpy_deg = [1.0]\n",
      "rotation_rpy_deg");
}

}  // namespace
}  // namespace deckhand
