#include <gtest/gtest.h>

#include "estimation/ekf_config.h"

namespace deckhand {
namespace {

TEST(EkfConfig, ReadsKeysWithUnits) {
  TomlDocument doc = TomlDocument::parse(
      "filter = \"per_axis\"\nhistory_s = 0.3\ninit_tilt_sigma_deg = 10.0\n"
      "max_gyro_deg_s = 1000.0\nreset_after_rejections = 4\n"
      "moire_position_sigma_min_m = 0.0002\nmoire_attitude_sigma_min_deg = 0.05\n",
      "ekf.toml");
  TableReader r = doc.root();
  const EkfConfig c = read_ekf_config(r);
  EXPECT_EQ(c.filter, FilterKind::kPerAxis);
  EXPECT_DOUBLE_EQ(c.history_s, 0.3);
  EXPECT_NEAR(c.init_tilt_sigma_rad, deg_to_rad(10.0), 1e-15);
  EXPECT_NEAR(c.max_gyro_rad_s, deg_to_rad(1000.0), 1e-12);
  EXPECT_EQ(c.reset_after_rejections, 4);
  EXPECT_DOUBLE_EQ(c.moire_position_sigma_min_m, 0.0002);
  EXPECT_NEAR(c.moire_attitude_sigma_min_rad, deg_to_rad(0.05), 1e-15);
  EXPECT_DOUBLE_EQ(c.vision_position_sigma_min_m, EkfConfig{}.vision_position_sigma_min_m);
  EXPECT_DOUBLE_EQ(c.target_velocity_tau_s, 0.0);  // off unless the target moves
  EXPECT_EQ(c.history_slots(), 62u);
}

TEST(EkfConfig, TypoNamesFileLineAndKey) {
  TomlDocument doc = TomlDocument::parse("history_s = 0.2\nhistroy_s = 0.3\n", "ekf.toml");
  TableReader r = doc.root();
  try {
    read_ekf_config(r);
    FAIL() << "accepted a misspelt key";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ekf.toml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("histroy_s"), std::string::npos) << e.what();
  }
}

TEST(EkfConfig, OutOfRangeAndInconsistentValuesAreErrors) {
  {
    TomlDocument doc = TomlDocument::parse("vision_gate_probability = 1.5\n", "e.toml");
    TableReader r = doc.root();
    EXPECT_THROW(read_ekf_config(r), ConfigError);
  }
  {
    TomlDocument doc = TomlDocument::parse("range_min_m = 5.0\nrange_max_m = 2.0\n", "e.toml");
    TableReader r = doc.root();
    EXPECT_THROW(read_ekf_config(r), ConfigError);
  }
  {
    TomlDocument doc = TomlDocument::parse("target_velocity_tau_s = 1.5\n", "e.toml");
    TableReader r = doc.root();
    EXPECT_DOUBLE_EQ(read_ekf_config(r).target_velocity_tau_s, 1.5);
  }
  for (const char* bad :
       {"target_velocity_tau_s = -1\n", "filter = \"per_axis\"\ntarget_velocity_tau_s = 1.0\n"}) {
    TomlDocument doc = TomlDocument::parse(bad, "e.toml");
    TableReader r = doc.root();
    try {
      read_ekf_config(r);
      FAIL() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("target_velocity_tau_s"), std::string::npos) << e.what();
    }
  }
  {
    TomlDocument doc = TomlDocument::parse("filter = \"kalman\"\n", "e.toml");
    TableReader r = doc.root();
    EXPECT_THROW(read_ekf_config(r), ConfigError);
  }
}

}  // namespace
}  // namespace deckhand
