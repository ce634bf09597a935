// Ground-truth comparison of `deckhand replay`: parsing (strict, FILE:LINE, good prefix kept)
// and the error figures (matched by frame number, yaw wrapped).
#include <gtest/gtest.h>

#include <cmath>

#include "replay/truth.h"

namespace deckhand::replay {
namespace {

constexpr const char* kHead = "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,extra\n";

TEST(Truth, ParsesRowsAndIgnoresExtraColumns) {
  const TruthFile t = parse_truth(std::string(kHead) +
                                      "0,0,0.1,0.2,-0.5,1,2,3,9\n"
                                      "2,66,0.1,0.2,-0.5,1,2,179.5,9\n",
                                  "t.csv");
  ASSERT_FALSE(t.error) << t.error->text();
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1].frame, 2u);
  EXPECT_DOUBLE_EQ(t.rows[0].xyz_m[2], -0.5);
  EXPECT_DOUBLE_EQ(t.rows[1].rpy_deg[2], 179.5);
}

TEST(Truth, FirstFaultNamesTheLineAndKeepsThePrefix) {
  const TruthFile t = parse_truth(std::string(kHead) +
                                      "0,0,0,0,-0.5,0,0,0\n"
                                      "1,33,0,0,nan,0,0,0\n"
                                      "2,66,0,0,-0.5,0,0,0\n",
                                  "t.csv");
  ASSERT_TRUE(t.error);
  EXPECT_EQ(t.error->text(), "t.csv:3: column 5 is missing or not a finite number");
  EXPECT_EQ(t.rows.size(), 1u);
  const TruthFile h = parse_truth("frame,t_ns,x,y,z\n", "h.csv");
  ASSERT_TRUE(h.error);
  EXPECT_EQ(h.error->line, 1);
  const TruthFile order =
      parse_truth(std::string(kHead) + "3,0,0,0,0,0,0,0\n2,1,0,0,0,0,0,0\n", "o.csv");
  ASSERT_TRUE(order.error);
  EXPECT_EQ(order.error->text(), "o.csv:3: frame 2 does not follow frame 3");
}

TEST(Truth, FiguresMatchFramesAndWrapYaw) {
  TruthComparison c(parse_truth(std::string(kHead) + "0,0,0,0,-0.5,0,0,179\n"
                                                     "1,33,0,0,-0.5,0,0,0\n"
                                                     "3,99,0,0,-0.5,0,0,0\n",
                                "t.csv"));
  const double p0[3] = {0.003, 0, -0.5};
  const double a0[3] = {0, 0, -179};  // 2° from 179 across the wrap
  c.add(0, p0, a0);
  const double p1[3] = {-0.004, 0, -0.5};
  const double a1[3] = {0, 1, 0};
  c.add(1, p1, a1);
  c.add(2, p1, a1);  // no truth row for frame 2
  const auto f = c.figures();
  EXPECT_EQ(f.compared, 2u);
  EXPECT_EQ(f.without_truth, 1u);
  EXPECT_NEAR(f.rmse_xyz_m[0], std::sqrt((9e-6 + 16e-6) / 2), 1e-12);
  EXPECT_NEAR(f.max_xyz_m[0], 0.004, 1e-12);
  EXPECT_NEAR(f.rmse_rpy_deg[2], std::sqrt(4.0 / 2), 1e-9);
  EXPECT_NEAR(f.max_rpy_deg[1], 1.0, 1e-12);
}

}  // namespace
}  // namespace deckhand::replay
