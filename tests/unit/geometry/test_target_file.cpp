#include <gtest/gtest.h>

#include "targets/target_file.h"

namespace deckhand {
namespace {

TEST(TargetFile, Mt1MatchesSpec) {
  const TargetFile f = load_target_file(DECKHAND_SOURCE_DIR "/config/targets/mt1.toml");
  ASSERT_TRUE(f.is_moire());
  const auto& m = std::get<MoireTarget>(f.target);
  EXPECT_EQ(m.gap_m, 0.012);
  EXPECT_EQ(m.refractive_index, 1.49);
  EXPECT_EQ(m.light('A').position_m, Vec2(0.12, -0.07));
  EXPECT_EQ(m.light('D').position_m, Vec2(-0.12, 0.12));
  ASSERT_EQ(m.windows.size(), 4u);
  const MoireWindow* fy = m.window("FY");
  ASSERT_NE(fy, nullptr);
  EXPECT_EQ(fy->axis, MoireAxis::kY);
  EXPECT_EQ(fy->wavelength_m, 0.001);
  EXPECT_EQ(fy->start_m, -0.065);
  EXPECT_TRUE(fy->fine);
  EXPECT_FALSE(m.window("CX")->fine);
}

TEST(TargetFile, H1VerticesMatchSpec) {
  const TargetFile f = load_target_file(DECKHAND_SOURCE_DIR "/config/targets/h1.toml");
  ASSERT_TRUE(f.is_h_marker());
  const auto& h = std::get<HMarkerTarget>(f.target);
  const auto v = h.vertices();
  // Uprights at |y| in [0.05, 0.09], x in [-0.15, 0.15]; crossbar |x| <= 0.02, |y| <= 0.05.
  EXPECT_TRUE(v[0].isApprox(Vec2(-0.15, -0.09)));
  EXPECT_TRUE(v[3].isApprox(Vec2(0.02, -0.05)));
  EXPECT_TRUE(v[6].isApprox(Vec2(0.15, 0.09)));
  EXPECT_TRUE(v[10].isApprox(Vec2(-0.02, -0.05)));
  EXPECT_EQ(h.ring_outer_radius_m, 0.30);
  EXPECT_EQ(h.polarity, MarkerPolarity::kLightOnDark);
}

}  // namespace
}  // namespace deckhand
