#include <gtest/gtest.h>

#include "core/image.h"

namespace deckhand {
namespace {

TEST(PixelFormat, ParsesV4l2Spellings) {
  EXPECT_EQ(parse_pixel_format("GREY"), PixelFormat::kGrey);
  EXPECT_EQ(parse_pixel_format("yuyv"), PixelFormat::kYuyv);
  EXPECT_EQ(parse_pixel_format("RGB3"), PixelFormat::kRgb24);
  EXPECT_EQ(parse_pixel_format("MJPG"), std::nullopt);
  EXPECT_EQ(frame_bytes(PixelFormat::kYuyv, 640, 480), 614400u);
  EXPECT_EQ(frame_bytes(PixelFormat::kRgb24, 752, 480), 1082880u);
}

}  // namespace
}  // namespace deckhand
