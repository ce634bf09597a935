// The shared link codec and the daemon's session: CRC check value, COBS round trips and
// resynchronisation on garbage, builders/parsers, configuration limits, STATUS decoding.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "firmware/ppm-encoder/ppm_link.h"
#include "rc/encoder_link.h"

namespace deckhand {
namespace {

TEST(PpmLink, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(ppmlink_crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x29B1);
}

std::vector<std::vector<std::uint8_t>> feed(ppmlink_decoder& d, const std::vector<std::uint8_t>& in,
                                            int* bad = nullptr) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::uint8_t b : in) {
    const std::uint8_t r = ppmlink_decoder_feed(&d, b);
    if (r == PPMLINK_FEED_FRAME) {
      out.emplace_back(d.buf, d.buf + d.len);
      ppmlink_decoder_consumed(&d);
    } else if (r == PPMLINK_FEED_BAD && bad != nullptr) {
      ++*bad;
    }
  }
  return out;
}

TEST(PpmLink, CobsRoundTripsAnyMessage) {
  std::mt19937 rng(3);
  ppmlink_decoder d;
  ppmlink_decoder_reset(&d);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> msg(1 + rng() % PPMLINK_MAX_MESSAGE);
    for (auto& b : msg) {
      b = (rng() % 4 == 0) ? 0 : static_cast<std::uint8_t>(rng());
    }
    std::uint8_t framed[PPMLINK_MAX_FRAME + 4];
    const std::size_t n = ppmlink_frame(msg.data(), msg.size(), framed, sizeof framed);
    ASSERT_GT(n, 0u);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      ASSERT_NE(framed[i], 0) << "a zero inside a frame";
    }
    const auto got = feed(d, {framed, framed + n});
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0], msg);
  }
}

TEST(PpmLink, ResynchronisesAfterGarbageAndOverlongFrames) {
  std::mt19937 rng(99);
  ppmlink_decoder d;
  ppmlink_decoder_reset(&d);
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t framed[PPMLINK_MAX_FRAME];
  const std::uint16_t ticks[4] = {3000, 3000, 2000, 3000};
  const std::size_t m = ppmlink_build_channels(7, ticks, 4, msg);
  const std::size_t n = ppmlink_frame(msg, m, framed, sizeof framed);
  int good = 0;
  int bad = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<std::uint8_t> stream(rng() % 300);
    for (auto& b : stream) {
      b = static_cast<std::uint8_t>(rng());
    }
    stream.insert(stream.end(), framed, framed + n);
    for (const auto& f : feed(d, stream, &bad)) {
      if (ppmlink_check(f.data(), f.size()) == PPMLINK_OK && f == std::vector(msg, msg + m)) {
        ++good;
      }
    }
  }
  EXPECT_EQ(good, 500) << "every packet after garbage decodes";
  EXPECT_GT(bad, 0);
  // 300 non-zero bytes overflow the buffer: a bad frame, then the next one is fine again.
  std::vector<std::uint8_t> longframe(300, 0x11);
  longframe.insert(longframe.begin(), 0);
  longframe.push_back(0);
  int bad2 = 0;
  EXPECT_TRUE(feed(d, longframe, &bad2).empty());
  EXPECT_EQ(bad2, 1);
  EXPECT_EQ(feed(d, {framed, framed + n}).size(), 1u);
}

ppmlink_config valid_config() {
  std::string why;
  auto c = EncoderLink::make_config(default_ppm_config(), &why);
  EXPECT_TRUE(c.has_value()) << why;
  return *c;
}

TEST(PpmLink, ConfigRoundTripAndLimits) {
  const ppmlink_config c = valid_config();
  EXPECT_EQ(c.channel_count, 8);
  EXPECT_EQ(c.frame_period_ticks, 45000);
  EXPECT_EQ(c.separator_ticks, 600);
  EXPECT_EQ(c.flags, PPMLINK_FLAG_FAILSAFE_STOP);
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  const std::size_t n = ppmlink_build_config(1, &c, msg);
  ASSERT_EQ(ppmlink_check(msg, n), PPMLINK_OK);
  ppmlink_config back{};
  ASSERT_EQ(ppmlink_parse_config(msg, n, &back), PPMLINK_OK);
  EXPECT_EQ(ppmlink_config_crc(&back), ppmlink_config_crc(&c));

  auto broken = c;
  broken.frame_period_ticks = 8 * 4000 + 1000;  // no room for the sync gap
  EXPECT_EQ(ppmlink_validate_config(&broken), PPMLINK_ERR_RANGE);
  broken = c;
  broken.failsafe_ticks[3] = 100;
  EXPECT_EQ(ppmlink_validate_config(&broken), PPMLINK_ERR_RANGE);
  broken = c;
  broken.flags = 0x80;
  EXPECT_EQ(ppmlink_validate_config(&broken), PPMLINK_ERR_RANGE);
  broken = c;
  broken.failsafe_timeout_ms = 5;
  EXPECT_EQ(ppmlink_validate_config(&broken), PPMLINK_ERR_RANGE);
  // A corrupted byte fails the CRC.
  msg[4] ^= 0x40;
  EXPECT_EQ(ppmlink_check(msg, n), PPMLINK_ERR_CRC);

  PpmConfig too_long = default_ppm_config();
  too_long.frame_period_us = 40000.0;
  std::string why;
  EXPECT_FALSE(EncoderLink::make_config(too_long, &why).has_value());
  EXPECT_NE(why.find("32767"), std::string::npos);
}

TEST(EncoderLink, ChannelsRoundToTicksAndClampToTheWindow) {
  EncoderLink link(valid_config());
  EXPECT_EQ(EncoderLink::ns_to_ticks(1'234'300), 2469);  // 1234.5 µs is the nearest tick
  EXPECT_EQ(EncoderLink::ns_to_ticks(1'234'200), 2468);
  ChannelFrame f;
  f.count = 8;
  f.width_ns = {1'500'000, 1'234'300, 900'000,   2'100'000,
                1'000'000, 1'000'000, 1'500'000, 1'500'000};
  EncoderLink::Packet p{};
  const std::size_t n = link.channels_packet(f, p);
  ASSERT_GT(n, 0u);
  EXPECT_EQ(link.stats().clamped_values, 2u);
  ppmlink_decoder d;
  ppmlink_decoder_reset(&d);
  const auto frames = feed(d, {p.begin(), p.begin() + static_cast<std::ptrdiff_t>(n)});
  ASSERT_EQ(frames.size(), 1u);
  std::uint16_t ticks[16];
  std::uint8_t count = 0;
  ASSERT_EQ(ppmlink_parse_channels(frames[0].data(), frames[0].size(), ticks, &count), PPMLINK_OK);
  ASSERT_EQ(count, 8);
  EXPECT_EQ(ticks[1], 2469);
  EXPECT_EQ(ticks[2], 2000);
  EXPECT_EQ(ticks[3], 4000);
  f.count = 4;
  EXPECT_EQ(link.channels_packet(f, p), 0u);
  EXPECT_EQ(link.stats().count_mismatch, 1u);
}

TEST(EncoderLink, DecodesStatusAndChecksTheConfiguration) {
  const ppmlink_config c = valid_config();
  EncoderLink link(c);
  ppmlink_status s{};
  s.version = PPMLINK_VERSION;
  s.state = PPMLINK_STATE_RUNNING;
  s.frames_sent = 123456;
  s.bad_packets = 3;
  s.config_crc = ppmlink_config_crc(&c);
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t framed[PPMLINK_MAX_FRAME];
  const std::size_t n = ppmlink_frame(msg, ppmlink_build_status(9, &s, msg), framed, sizeof framed);
  std::vector<std::uint8_t> stream = {0x42, 0x17, 0x00};  // garbage first
  stream.insert(stream.end(), framed, framed + n);
  EXPECT_EQ(link.receive(stream), 1);
  ASSERT_TRUE(link.has_status());
  EXPECT_EQ(link.status().frames_sent, 123456u);
  EXPECT_EQ(link.status().bad_packets, 3);
  EXPECT_TRUE(link.encoder_configured());
  EXPECT_EQ(link.stats().bad_frames, 1u);
  s.config_crc ^= 1;  // another configuration (e.g. another daemon's)
  const std::size_t n2 =
      ppmlink_frame(msg, ppmlink_build_status(10, &s, msg), framed, sizeof framed);
  EXPECT_EQ(link.receive({framed, n2}), 1);
  EXPECT_FALSE(link.encoder_configured());
}

}  // namespace
}  // namespace deckhand
