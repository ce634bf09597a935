// Sidecar parsing and the raw dump reader: every fault names its file and line (or byte
// offset), and the rows before it are kept.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "replay/pose_csv.h"
#include "replay/raw_dump.h"
#include "replay/sidecars.h"

namespace deckhand::replay {
namespace {

TEST(Timestamps, ParsesAndKeepsGapsAsFrameNumbers) {
  const auto f = parse_timestamps("frame,t_ns\r\n0,1000\n1,34000\n3,101000\n\n\n", "x.ts.csv");
  ASSERT_FALSE(f.error) << f.error->text();
  ASSERT_EQ(f.rows.size(), 3u);
  EXPECT_EQ(f.rows[2].frame, 3u);
  EXPECT_EQ(f.rows[2].t_ns, 101000);
}

TEST(Timestamps, ErrorsNameFileAndLineAndKeepThePrefix) {
  struct Case {
    const char* text;
    int line;
    const char* needle;
    std::size_t good;
  } cases[] = {
      {"frame,t\n0,1\n", 1, "expected the header 'frame,t_ns'", 0},
      {"frame,t_ns\n0,1\n1,x2\n", 3, "t_ns 'x2' is not an integer", 1},
      {"frame,t_ns\n0,10\n1,5\n", 3, "not after the previous row's 10", 1},
      {"frame,t_ns\n0,10\n2,20\n1,30\n", 4, "frame 1 does not follow frame 2", 2},
      {"frame,t_ns\n0,10\n1,20,3\n", 3, "expected 2 fields, found 3", 1},
      {"frame,t_ns\n0,10\n\n1,20\n", 3, "blank line inside the data", 1},
      {"frame,t_ns\n-1,10\n", 2, "frame '-1' is not a non-negative integer", 0},
  };
  for (const auto& c : cases) {
    const auto f = parse_timestamps(c.text, "d.raw.ts.csv");
    ASSERT_TRUE(f.error) << c.text;
    EXPECT_EQ(f.error->line, c.line) << c.text;
    EXPECT_NE(f.error->text().find(c.needle), std::string::npos) << f.error->text();
    EXPECT_EQ(f.error->text().rfind("d.raw.ts.csv:" + std::to_string(c.line) + ": ", 0), 0u);
    EXPECT_EQ(f.rows.size(), c.good) << c.text;
  }
  EXPECT_TRUE(parse_timestamps("", "e.csv").error);
}

TEST(Imu, ParsesAndRangeChecks) {
  const auto ok = parse_imu(
      "t_ns,gx,gy,gz,ax,ay,az\n5,0.01,-0.02,0.003,0.1,-0.2,-9.81\n6,0,0,0,0,0,-9.8\n", "i");
  ASSERT_FALSE(ok.error);
  ASSERT_EQ(ok.samples.size(), 2u);
  EXPECT_DOUBLE_EQ(ok.samples[0].accel_m_s2.z(), -9.81);
  const auto deg =
      parse_imu("t_ns,gx,gy,gz,ax,ay,az\n5,0,0,0,0,0,-9.8\n6,90,0,0,0,0,-9.8\n", "v.imu.csv");
  ASSERT_TRUE(deg.error);
  EXPECT_EQ(deg.error->line, 3);
  EXPECT_NE(deg.error->text().find("gx = 90 is beyond"), std::string::npos) << deg.error->text();
  EXPECT_EQ(deg.samples.size(), 1u);
  const auto nan = parse_imu("t_ns,gx,gy,gz,ax,ay,az\n5,nan,0,0,0,0,-9.8\n", "v.imu.csv");
  ASSERT_TRUE(nan.error);
  EXPECT_NE(nan.error->text().find("gx 'nan' is not a finite number"), std::string::npos);
}

TEST(RawDump, ReadsFramesAndReportsTheTruncatedTail) {
  const std::string path = std::string(DECKHAND_BINARY_DIR) + "/test_rawdump.raw";
  {
    std::ofstream f(path, std::ios::binary);
    for (int i = 0; i < 3 * 64 + 10; ++i) {
      f.put(static_cast<char>(i / 64));
    }
  }
  RawDumpReader r(path, 64);
  EXPECT_EQ(r.frame_count(), 3u);
  ASSERT_TRUE(r.error());
  EXPECT_EQ(r.error()->byte_offset, 192);
  EXPECT_NE(r.error()->text().find("byte offset 192: truncated frame 3: 10 of 64 bytes"),
            std::string::npos)
      << r.error()->text();
  std::vector<std::uint8_t> buf(64);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(r.next(buf));
    EXPECT_EQ(buf[0], i);
    EXPECT_EQ(buf[63], i);
  }
  EXPECT_FALSE(r.next(buf));
  RawDumpReader missing(path + ".nope", 64);
  EXPECT_EQ(missing.frame_count(), 0u);
  ASSERT_TRUE(missing.error());
  EXPECT_NE(missing.error()->text().find("cannot open"), std::string::npos);
  std::remove(path.c_str());
}

TEST(PoseCsv, FixedDecimalsNoNegativeZeroEmptyNaN) {
  std::string s;
  append_fixed(&s, -1e-9, 6);
  s += '|';
  append_fixed(&s, std::nan(""), 6);
  s += '|';
  append_fixed(&s, -0.1234565, 6);
  s += '|';
  append_fixed(&s, 3.0, 0);
  EXPECT_EQ(s, "0.000000||-0.123456|3");  // -0.1234565 is just below ...65 in binary
  EXPECT_EQ(decimals_for("x_m"), 6);
  EXPECT_EQ(decimals_for("yaw_eq17_deg"), 5);
  EXPECT_EQ(decimals_for("wrap_fx"), 0);
}

}  // namespace
}  // namespace deckhand::replay
