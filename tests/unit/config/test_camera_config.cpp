#include <gtest/gtest.h>

#include "config/daemon_config.h"

namespace deckhand {
namespace {

DaemonConfig parse(const std::string& text) {
  TomlDocument doc = TomlDocument::parse(text, "/etc/deckhand/d.toml");
  TableReader r = doc.root();
  return read_daemon_config(r);
}

TEST(CameraConfig, ShippedExampleHasTheDefaults) {
  const DaemonConfig c = load_daemon_config(DECKHAND_SOURCE_DIR "/config/deckhand.toml");
  EXPECT_EQ(c.camera.device, "/dev/video0");
  EXPECT_EQ(c.camera.model_path, DECKHAND_SOURCE_DIR "/config/cameras/cam-moire.toml");
  EXPECT_DOUBLE_EQ(c.camera.fps, 30.0);
  EXPECT_EQ(c.camera.buffers, 4);
  EXPECT_EQ(c.camera.exposure_us, 0);
  EXPECT_EQ(c.camera.gain, -1);
}

TEST(CameraConfig, ModelPathIsRelativeToTheDaemonFile) {
  EXPECT_EQ(parse("[camera]\nmodel = \"cams/x.toml\"\n").camera.model_path,
            "/etc/deckhand/cams/x.toml");
  EXPECT_EQ(parse("[camera]\nmodel = \"/opt/x.toml\"\n").camera.model_path, "/opt/x.toml");
}

TEST(CameraConfig, ValuesAreRead) {
  const DaemonConfig c = parse(
      "[camera]\ndevice = \"/dev/v4l/by-id/usb-x-video-index0\"\nfps = 15\nbuffers = 6\n"
      "exposure_us = 8000\ngain = 12\nstall_timeout_ms = 500\nreconnect_min_ms = 50\n"
      "reconnect_max_ms = 800\n");
  EXPECT_EQ(c.camera.device, "/dev/v4l/by-id/usb-x-video-index0");
  EXPECT_DOUBLE_EQ(c.camera.fps, 15.0);
  EXPECT_EQ(c.camera.buffers, 6);
  EXPECT_EQ(c.camera.exposure_us, 8000);
  EXPECT_EQ(c.camera.gain, 12);
  EXPECT_EQ(c.camera.stall_timeout_ms, 500);
  EXPECT_EQ(c.camera.reconnect_min_ms, 50);
  EXPECT_EQ(c.camera.reconnect_max_ms, 800);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse(text);
    FAIL() << "accepted: " << text;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CameraConfig, ErrorsNameTheLineAndKey) {
  expect_error("[camera]\nbufers = 4\n", "d.toml:2:1: camera.bufers: unknown key");
  expect_error("[camera]\nbuffers = 1\n", "camera.buffers");
  expect_error("[camera]\ndevice = \"\"\n", "camera.device");
  // The back-off cap may not be below its start.
  expect_error("[camera]\nreconnect_min_ms = 500\nreconnect_max_ms = 100\n",
               "camera.reconnect_max_ms");
}

}  // namespace
}  // namespace deckhand
