#include <gtest/gtest.h>

#include "control/control_config.h"

namespace deckhand {
namespace {

TEST(ControlConfig, ReadsSectionsWithUnits) {
  TomlDocument doc = TomlDocument::parse(
      "stabilisation = \"angle\"\nmax_tilt_deg = 20.0\n[xy]\ngain_per_s2 = 1.2\n"
      "lead_zero_rad_s = 0.5\nlead_pole_rad_s = 4.0\n[z]\nkp_per_s2 = 5.0\n[yaw]\n"
      "max_rate_deg_s = 45.0\n",
      "c.toml");
  TableReader r = doc.root();
  const ControlConfig c = read_control_config(r);
  EXPECT_EQ(c.stabilisation, Stabilisation::kAngle);
  EXPECT_NEAR(c.max_tilt_rad, deg_to_rad(20.0), 1e-15);
  EXPECT_DOUBLE_EQ(c.position.gain, 1.2);
  EXPECT_DOUBLE_EQ(c.position.pole_rad_s, 4.0);
  EXPECT_DOUBLE_EQ(c.z_kp_per_s2, 5.0);
  EXPECT_NEAR(c.max_yaw_rate_rad_s, deg_to_rad(45.0), 1e-15);
}

TEST(ControlConfig, LagInsteadOfLeadIsRejectedWithItsLocation) {
  TomlDocument doc =
      TomlDocument::parse("[attitude]\nlead_zero_rad_s = 10.0\nlead_pole_rad_s = 2.0\n", "c.toml");
  TableReader r = doc.root();
  try {
    read_control_config(r);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("c.toml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("attitude.lead_pole_rad_s"), std::string::npos)
        << e.what();
  }
}

TEST(ControlConfig, HoverOutsideCollectiveLimitsIsRejected) {
  TomlDocument doc = TomlDocument::parse("hover_collective = 0.9\ncollective_max = 0.8\n", "c");
  TableReader r = doc.root();
  EXPECT_THROW(read_control_config(r), ConfigError);
}

}  // namespace
}  // namespace deckhand
