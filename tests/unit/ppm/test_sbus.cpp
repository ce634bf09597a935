// SBUS encoder against an independent bit-by-bit decoder written from the frame definition.
#include <gtest/gtest.h>

#include <array>
#include <random>

#include "rc/sbus_codec.h"
#include "sbus_decode.h"

namespace deckhand {
namespace {

std::array<int, 16> decode_channels(const SbusFrame& f) {
  return test::sbus_channels(f.data());
}

TEST(Sbus, ScalingMatchesTheReferencePoints) {
  EXPECT_EQ(sbus_counts_from_ns(1'500'000), 992);
  EXPECT_EQ(sbus_counts_from_ns(987'500), 172);
  EXPECT_EQ(sbus_counts_from_ns(2'011'875), 1811);
  EXPECT_EQ(sbus_counts_from_ns(100'000), 0);
  EXPECT_EQ(sbus_counts_from_ns(3'000'000), 2047);
}

TEST(Sbus, FrameLayoutAndRoundTrip) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    ChannelFrame f;
    f.count = 16;
    std::array<int, 16> expect{};
    for (int i = 0; i < 16; ++i) {
      const int counts = static_cast<int>(rng() % 2048);
      expect[static_cast<std::size_t>(i)] = counts;
      f.width_ns[static_cast<std::size_t>(i)] = 880'000 + counts * 625;
    }
    SbusFrame out;
    encode_sbus(f, kSbusFlagFailsafe | kSbusFlagCh17, out);
    ASSERT_EQ(out[0], 0x0F);
    ASSERT_EQ(out[24], 0x00);
    EXPECT_EQ(out[23], kSbusFlagFailsafe | kSbusFlagCh17);
    EXPECT_EQ(decode_channels(out), expect);
  }
}

TEST(Sbus, MissingChannelsAreCentred) {
  ChannelFrame f;
  f.count = 4;
  f.width_ns = {1'000'000, 2'000'000, 1'500'000, 1'250'000};
  SbusFrame out;
  encode_sbus(f, 0, out);
  const auto ch = decode_channels(out);
  EXPECT_EQ(ch[0], 192);
  EXPECT_EQ(ch[1], 1792);
  EXPECT_EQ(ch[2], 992);
  EXPECT_EQ(ch[3], 592);
  for (int i = 4; i < 16; ++i) {
    EXPECT_EQ(ch[static_cast<std::size_t>(i)], 992);
  }
}

}  // namespace
}  // namespace deckhand
