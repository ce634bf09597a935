// SBUS in (the pilot's receiver): frames unpacked as the independent bit-by-bit reader does,
// round trips through our encoder, flags, and resynchronisation after noise and torn frames.
#include <gtest/gtest.h>

#include <vector>

#include "rc/sbus_decoder.h"
#include "tests/unit/ppm/sbus_decode.h"

namespace deckhand {
namespace {

SbusFrame frame_with(const std::array<int, 16>& counts, std::uint8_t flags) {
  ChannelFrame f;
  f.count = 16;
  for (int i = 0; i < 16; ++i) {
    // A width whose nearest count is counts[i]: 880 µs + counts × 0.625 µs.
    f.width_ns[static_cast<std::size_t>(i)] = 880'000 + counts[static_cast<std::size_t>(i)] * 625;
  }
  SbusFrame out;
  encode_sbus(f, flags, out);
  return out;
}

TEST(SbusDecoder, UnpacksAsTheIndependentReader) {
  std::array<int, 16> counts{};
  for (int i = 0; i < 16; ++i) {
    counts[static_cast<std::size_t>(i)] = (i * 131 + 172) % 2048;
  }
  const SbusFrame f = frame_with(counts, kSbusFlagFrameLost);
  const SbusChannels c = decode_sbus(f);
  const auto ref = test::sbus_channels(f.data());
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(c.counts[static_cast<std::size_t>(i)], ref[static_cast<std::size_t>(i)]) << i;
    EXPECT_EQ(c.counts[static_cast<std::size_t>(i)], counts[static_cast<std::size_t>(i)]) << i;
  }
  EXPECT_TRUE(c.frame_lost());
  EXPECT_FALSE(c.failsafe());
  // Channel 1 all ones, the rest zero: bits 0..10 set, i.e. bytes 1 and 2 = 0xFF, 0x07.
  SbusFrame raw{};
  raw[0] = kSbusHeader;
  raw[1] = 0xFF;
  raw[2] = 0x07;
  const SbusChannels one = decode_sbus(raw);
  EXPECT_EQ(one.counts[0], 2047);
  EXPECT_EQ(one.counts[1], 0);
  EXPECT_DOUBLE_EQ(decode_sbus(frame_with({992}, 0)).width_us(0), 1500.0);
}

TEST(SbusDecoder, StreamsResynchronisesAndCounts) {
  std::array<int, 16> a{}, b{};
  a.fill(172);
  b.fill(1811);
  const SbusFrame fa = frame_with(a, 0), fb = frame_with(b, kSbusFlagFailsafe);
  std::vector<std::uint8_t> stream = {0x12, 0x34, 0x00};  // noise before the first frame
  stream.insert(stream.end(), fa.begin(), fa.end());
  // A torn frame: the header and 10 bytes, then a whole frame right after it.
  stream.insert(stream.end(), fb.begin(), fb.begin() + 11);
  stream.insert(stream.end(), fb.begin(), fb.end());
  stream.insert(stream.end(), fa.begin(), fa.end());
  SbusDecoder d;
  std::vector<SbusChannels> got;
  // Fed in uneven pieces, as reads from a tty come.
  std::size_t pos = 0;
  for (std::size_t piece : {5u, 1u, 17u, 30u, 2u, 100u}) {
    const std::size_t n = std::min(piece, stream.size() - pos);
    d.feed(std::span<const std::uint8_t>(stream.data() + pos, n),
           [&](const SbusChannels& c) { got.push_back(c); });
    pos += n;
  }
  ASSERT_EQ(pos, stream.size());
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].counts[5], 172);
  EXPECT_EQ(got[1].counts[5], 1811);
  EXPECT_TRUE(got[1].failsafe());
  EXPECT_EQ(got[2].counts[15], 172);
  EXPECT_EQ(d.stats().frames, 3u);
  EXPECT_EQ(d.stats().failsafe_frames, 1u);
  EXPECT_GE(d.stats().bad_footers, 1u);
  EXPECT_GE(d.stats().skipped_bytes, 3u);
}

}  // namespace
}  // namespace deckhand
