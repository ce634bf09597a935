#include <gtest/gtest.h>

#include "dronecan/can_config.h"

namespace deckhand::dronecan {
namespace {

TEST(CanConfig, ReadsAndRangeChecks) {
  auto doc =
      TomlDocument::parse("[can]\nenabled = true\niface = \"vcan0\"\nnode_id = 7\n", "c.toml");
  auto root = doc.root();
  auto t = root.table("can");
  const CanConfig c = read_can_config(t);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.iface, "vcan0");
  EXPECT_EQ(c.node_id, 7);
  auto bad = TomlDocument::parse("[can]\nnode_id = 128\n", "bad.toml");
  auto broot = bad.root();
  auto bt = broot.table("can");
  try {
    read_can_config(bt);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deckhand::dronecan
