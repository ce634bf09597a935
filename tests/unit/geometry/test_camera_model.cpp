#include <gtest/gtest.h>

#include "geometry/camera_file.h"

namespace deckhand {
namespace {

CameraModel load(const char* name) {
  return load_camera_file(std::string(DECKHAND_SOURCE_DIR "/config/cameras/") + name + ".toml")
      .model;
}

TEST(CameraModel, ReferenceFilesMatchSpec) {
  const CameraModel m = load("cam-moire");
  EXPECT_EQ(m.width(), 640);
  EXPECT_EQ(m.pixel_format(), PixelFormat::kYuyv);
  EXPECT_EQ(m.intrinsics().fx, 600.0);
  EXPECT_EQ(m.distortion().k1, -0.25);
  const CameraModel p = load("cam-pelican");
  EXPECT_EQ(p.width(), 752);
  EXPECT_EQ(p.distortion().k1, -0.57281);
  EXPECT_EQ(p.intrinsics().cy, 215.66086);
}

TEST(CameraModel, UndistortInvertsDistortOverTheWholeImage) {
  for (const char* name : {"cam-moire", "cam-pelican"}) {
    const CameraModel m = load(name);
    double worst = 0;
    for (int v = 0; v < m.height(); v += 8) {
      for (int u = 0; u < m.width(); u += 8) {
        const Vec2 px(u, v);
        const auto xn = m.undistort_pixel(px);
        ASSERT_TRUE(xn.has_value()) << name << " " << u << "," << v;
        const Vec2 back = m.normalized_to_pixel(m.distort_normalized(*xn));
        worst = std::max(worst, (back - px).norm());
      }
    }
    EXPECT_LT(worst, 1e-9) << name;
  }
}

TEST(CameraModel, ProjectsPrincipalRayToPrincipalPoint) {
  const CameraModel m = load("cam-moire");
  const auto px = m.project(Vec3(0, 0, 2));
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 319.5, 1e-12);
  EXPECT_NEAR(px->y(), 239.5, 1e-12);
  EXPECT_FALSE(m.project(Vec3(0, 0, -1)).has_value());
}

TEST(CameraFile, TextRoundTrips) {
  const CameraFile f = load_camera_file(DECKHAND_SOURCE_DIR "/config/cameras/cam-pelican.toml");
  const std::string text = camera_file_text(f.model, f.sensor, "round trip");
  TomlDocument doc = TomlDocument::parse(text, "rt.toml");
  TableReader r = doc.root();
  const CameraFile g = read_camera_file(r);
  EXPECT_EQ(g.model.intrinsics().fx, f.model.intrinsics().fx);
  EXPECT_EQ(g.model.distortion().p2, f.model.distortion().p2);
  EXPECT_EQ(g.sensor.read_noise_dn, f.sensor.read_noise_dn);
}

TEST(CameraFile, MissingIntrinsicIsNamed) {
  TomlDocument doc = TomlDocument::parse(
      "name=\"x\"\nwidth_px=64\nheight_px=48\npixel_format=\"GREY\"\n[intrinsics]\nfx_px=1\n"
      "fy_px=1\ncx_px=1\n",
      "c.toml");
  TableReader r = doc.root();
  try {
    read_camera_file(r);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("intrinsics.cy_px: missing"), std::string::npos);
  }
}

}  // namespace
}  // namespace deckhand
