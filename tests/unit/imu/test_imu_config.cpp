#include <gtest/gtest.h>

#include "imu/imu_config.h"

namespace deckhand::imu {
namespace {

TEST(ImuConfig, ReadsKeysAndDefaults) {
  auto doc = TomlDocument::parse(
      "[imu]\nprotocol = \"mip\"\ndevice = \"/dev/ttyACM0\"\nrate_hz = 200.0\n", "t.toml");
  auto root = doc.root();
  auto t = root.table("imu");
  const ImuConfig c = read_imu_config(t);
  EXPECT_EQ(c.protocol, ImuProtocol::kMip);
  EXPECT_EQ(c.device, "/dev/ttyACM0");
  EXPECT_EQ(c.baud, 115200u);  // the MIP default
  EXPECT_DOUBLE_EQ(c.rate_hz, 200.0);
}

TEST(ImuConfig, ErrorsNameTheFileAndKey) {
  auto doc = TomlDocument::parse("[imu]\nprotocol = \"gx1\"\nbuad = 38400\n", "bad.toml");
  auto root = doc.root();
  auto t = root.table("imu");
  try {
    read_imu_config(t);
    FAIL() << "unknown key accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.toml"), std::string::npos) << what;
    EXPECT_NE(what.find("imu.buad"), std::string::npos) << what;
  }
  auto doc2 = TomlDocument::parse("[imu]\nprotocol = \"gx3\"\n", "bad2.toml");
  auto root2 = doc2.root();
  auto t2 = root2.table("imu");
  EXPECT_THROW(read_imu_config(t2), ConfigError);
}

}  // namespace
}  // namespace deckhand::imu
