// Pure negotiation and accounting logic of the camera driver: fourcc mapping, refusal messages,
// frame intervals, sequence-number drop accounting, reconnect back-off.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include "drivers/camera/backoff.h"
#include "drivers/camera/capture_types.h"
#include "drivers/camera/formats.h"
#include "drivers/camera/sequence_tracker.h"

namespace deckhand::camera {
namespace {

TEST(Fourcc, MatchesTheKernelHeaders) {
  // Our constexpr builder against the kernel's own macro values.
  EXPECT_EQ(fourcc('Y', 'U', 'Y', 'V'), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
  EXPECT_EQ(fourcc('G', 'R', 'E', 'Y'), static_cast<std::uint32_t>(V4L2_PIX_FMT_GREY));
  EXPECT_EQ(fourcc('R', 'G', 'B', '3'), static_cast<std::uint32_t>(V4L2_PIX_FMT_RGB24));
  EXPECT_EQ(fourcc_of(PixelFormat::kYuyv), static_cast<std::uint32_t>(V4L2_PIX_FMT_YUYV));
  for (PixelFormat f : {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kRgb24,
                        PixelFormat::kY16, PixelFormat::kZ16}) {
    EXPECT_EQ(pixel_format_of(fourcc_of(f)), f);
  }
  // The depth formats of ToF modules (issue 11): 16-bit little-endian, 2 bytes a pixel.
  EXPECT_EQ(fourcc_of(PixelFormat::kY16), static_cast<std::uint32_t>(V4L2_PIX_FMT_Y16));
  EXPECT_EQ(fourcc_of(PixelFormat::kZ16), static_cast<std::uint32_t>(V4L2_PIX_FMT_Z16));
  EXPECT_EQ(frame_bytes(PixelFormat::kZ16, 165, 120), 165u * 120u * 2u);
  EXPECT_TRUE(is_depth(PixelFormat::kY16));
  EXPECT_FALSE(is_depth(PixelFormat::kGrey));
  EXPECT_FALSE(pixel_format_of(V4L2_PIX_FMT_Y16_BE));  // big-endian: not what the fitter reads
  EXPECT_FALSE(pixel_format_of(V4L2_PIX_FMT_NV12));
  EXPECT_FALSE(pixel_format_of(V4L2_PIX_FMT_MJPEG));
}

TEST(Fourcc, TextAndParsing) {
  EXPECT_EQ(fourcc_text(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(fourcc_text(V4L2_PIX_FMT_RGB24), "RGB3");
  EXPECT_EQ(fourcc_text(V4L2_PIX_FMT_Y16_BE), "Y16-BE");
  EXPECT_EQ(parse_fourcc("RGB24"), V4L2_PIX_FMT_RGB24);
  EXPECT_EQ(parse_fourcc("rgb3"), V4L2_PIX_FMT_RGB24);
  EXPECT_EQ(parse_fourcc("grey"), V4L2_PIX_FMT_GREY);
  EXPECT_EQ(parse_fourcc("NV12"), V4L2_PIX_FMT_NV12);
  EXPECT_EQ(parse_fourcc("MJPG"), V4L2_PIX_FMT_MJPEG);
  EXPECT_EQ(parse_fourcc("Y16"), fourcc('Y', '1', '6', ' '));
  EXPECT_EQ(parse_fourcc("z16"), static_cast<std::uint32_t>(V4L2_PIX_FMT_Z16));
  // The main camera's parser takes image formats only.
  EXPECT_FALSE(parse_pixel_format("Y16"));
  EXPECT_EQ(parse_depth_format("Z16"), PixelFormat::kZ16);
  EXPECT_FALSE(parse_fourcc(""));
  EXPECT_FALSE(parse_fourcc("TOOLONG"));
  EXPECT_FALSE(parse_fourcc("A B"));
}

FormatOffer offer(std::initializer_list<std::pair<std::uint32_t, const char*>> list) {
  FormatOffer o;
  for (auto [code, name] : list) {
    o.add(code, name);
  }
  return o;
}

TEST(FormatNegotiation, AcceptsOnlyOurFormatsThatTheDeviceOffers) {
  const FormatOffer o =
      offer({{V4L2_PIX_FMT_YUYV, "YUYV 4:2:2"}, {V4L2_PIX_FMT_MJPEG, "Motion-JPEG"}});
  EXPECT_TRUE(acceptable(o, V4L2_PIX_FMT_YUYV));
  EXPECT_FALSE(acceptable(o, V4L2_PIX_FMT_MJPEG));  // offered, but not a format we read
  EXPECT_FALSE(acceptable(o, V4L2_PIX_FMT_GREY));   // ours, but not offered
}

TEST(FormatNegotiation, RefusalListsWhatTheDeviceOffers) {
  const FormatOffer o =
      offer({{V4L2_PIX_FMT_YUYV, "YUYV 4:2:2"}, {V4L2_PIX_FMT_MJPEG, "Motion-JPEG"}});
  const std::string unsupported = format_refusal(o, V4L2_PIX_FMT_MJPEG, "/dev/video3");
  EXPECT_NE(unsupported.find("/dev/video3"), std::string::npos) << unsupported;
  EXPECT_NE(unsupported.find("MJPG refused"), std::string::npos) << unsupported;
  EXPECT_NE(unsupported.find("deckhand reads GREY, YUYV and RGB24"), std::string::npos);
  EXPECT_NE(unsupported.find("YUYV (YUYV 4:2:2) [usable]"), std::string::npos) << unsupported;
  EXPECT_NE(unsupported.find("MJPG (Motion-JPEG)"), std::string::npos) << unsupported;
  EXPECT_EQ(unsupported.find("MJPG (Motion-JPEG) [usable]"), std::string::npos);

  const std::string absent = format_refusal(o, V4L2_PIX_FMT_GREY, "/dev/video3");
  EXPECT_NE(absent.find("GREY refused: the device does not offer it"), std::string::npos) << absent;
  EXPECT_NE(format_refusal(FormatOffer(), V4L2_PIX_FMT_GREY, "x").find("no capture formats"),
            std::string::npos);
}

TEST(FormatNegotiation, OfferIsBoundedAndNeverOverflows) {
  FormatOffer o;
  for (std::uint32_t i = 0; i < FormatOffer::kMax + 10; ++i) {
    o.add(i, "a description that is longer than the thirty-one characters kept");
  }
  EXPECT_EQ(o.count, FormatOffer::kMax);
  EXPECT_EQ(std::string(o.formats[0].description.data()).size(), 31u);
}

TEST(FrameIntervals, FromFramesPerSecond) {
  EXPECT_EQ(interval_for_fps(30.0).numerator, 1u);
  EXPECT_EQ(interval_for_fps(30.0).denominator, 30u);
  const FrameInterval ntsc = interval_for_fps(29.97);
  EXPECT_EQ(ntsc.numerator, 100u);
  EXPECT_EQ(ntsc.denominator, 2997u);
  EXPECT_DOUBLE_EQ(ntsc.fps(), 29.97);
  const FrameInterval half = interval_for_fps(7.5);
  EXPECT_EQ(half.numerator, 2u);
  EXPECT_EQ(half.denominator, 15u);
  EXPECT_FALSE(interval_for_fps(0.0).valid());
  EXPECT_FALSE(interval_for_fps(-5.0).valid());
  EXPECT_DOUBLE_EQ(FrameInterval{}.fps(), 0.0);
}

TEST(SequenceTracker, NormalisesAgainstTheFirstFrame) {
  SequenceTracker t;
  const auto a = t.observe(1000);
  EXPECT_EQ(a.index, 0u);
  EXPECT_EQ(a.dropped, 0u);
  EXPECT_EQ(t.observe(1001).index, 1u);
  const auto gap = t.observe(1004);  // 1002 and 1003 never arrived
  EXPECT_EQ(gap.index, 4u);
  EXPECT_EQ(gap.dropped, 2u);
  EXPECT_EQ(t.dropped(), 2u);
}

TEST(SequenceTracker, WrapsAt32BitsWithoutInventingDrops) {
  SequenceTracker t;
  t.observe(0xffff'fffeu);
  EXPECT_EQ(t.observe(0xffff'ffffu).dropped, 0u);
  const auto wrapped = t.observe(0u);
  EXPECT_EQ(wrapped.dropped, 0u);
  EXPECT_EQ(wrapped.index, 2u);
  EXPECT_EQ(t.observe(2u).dropped, 1u);
}

TEST(SequenceTracker, BackwardsIsARestartNotFourBillionDrops) {
  SequenceTracker t;
  t.observe(500);
  t.observe(501);
  const auto back = t.observe(3);
  EXPECT_TRUE(back.restarted);
  EXPECT_EQ(back.dropped, 0u);
  EXPECT_EQ(back.index, 2u);
  EXPECT_TRUE(t.observe(3).restarted);  // a repeat too
  EXPECT_EQ(t.restarts(), 2u);
  EXPECT_EQ(t.dropped(), 0u);
}

TEST(SequenceTracker, NewSessionContinuesTheIndex) {
  SequenceTracker t;
  t.observe(10);
  t.observe(11);
  t.new_session();  // reconnect: the device counts from anywhere again
  const auto first = t.observe(0);
  EXPECT_EQ(first.index, 2u);
  EXPECT_EQ(first.dropped, 0u);
  EXPECT_FALSE(first.restarted);
  EXPECT_EQ(t.observe(1).index, 3u);
}

TEST(Backoff, DoublesUpToTheCapAndResets) {
  Backoff b(100, 750);
  b.schedule(1000);
  EXPECT_EQ(b.next_attempt_ns(), 1100);
  EXPECT_FALSE(b.due(1099));
  EXPECT_TRUE(b.due(1100));
  b.schedule(1100);
  EXPECT_EQ(b.next_attempt_ns(), 1300);
  b.schedule(1300);
  EXPECT_EQ(b.next_attempt_ns(), 1700);
  b.schedule(1700);
  EXPECT_EQ(b.next_attempt_ns(), 2450);  // capped at 750
  b.schedule(2450);
  EXPECT_EQ(b.next_attempt_ns(), 3200);
  b.reset();
  EXPECT_EQ(b.delay_ns(), 100);
  EXPECT_TRUE(b.due(0));
}

TEST(Backoff, DegenerateRangesStaySane) {
  Backoff zero(0, 0);
  zero.schedule(5);
  EXPECT_TRUE(zero.due(5));
  Backoff inverted(200, 50);  // max below min: min wins
  inverted.schedule(0);
  inverted.schedule(0);
  EXPECT_EQ(inverted.next_attempt_ns(), 200);
}

TEST(Describe, NamesEverythingGranted) {
  GrantedFormat g;
  g.requested_device = "/dev/v4l/by-id/usb-cam";
  g.device_path = "/dev/video2";
  g.driver = "uvcvideo";
  g.card = "Cam";
  g.bus_info = "usb-1";
  g.format = PixelFormat::kYuyv;
  g.width_px = 640;
  g.height_px = 480;
  g.stride_bytes = 1280;
  g.image_bytes = 614400;
  g.fps = 30;
  g.fps_settable = true;
  g.buffers = 4;
  g.gain = 12;
  const std::string s = describe(g);
  EXPECT_NE(s.find("/dev/video2 (via /dev/v4l/by-id/usb-cam)"), std::string::npos) << s;
  EXPECT_NE(s.find("YUYV 640x480, stride 1280 B, image 614400 B, 30.000 fps, 4 buffers"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("gain 12"), std::string::npos);
  EXPECT_EQ(s.find("exposure"), std::string::npos);
}

}  // namespace
}  // namespace deckhand::camera
