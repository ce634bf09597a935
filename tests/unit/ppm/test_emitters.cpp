// Emitters over real file descriptors: the timeline file, the encoder protocol over a socket
// pair, SBUS through a pty configured 100000 8E2, GPIO edges through a recording line.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/ppm/encoder_emitter.h"
#include "drivers/ppm/file_emitter.h"
#include "drivers/ppm/gpio_emitter.h"
#include "drivers/ppm/gpio_line.h"
#include "drivers/ppm/sbus_emitter.h"
#include "firmware/ppm-encoder/ppm_link.h"
#include "ppm_decode.h"
#include "tests/support/files.h"

namespace deckhand {
namespace {

ChannelFrame frame_of(std::vector<double> us) {
  ChannelFrame f;
  f.count = static_cast<int>(us.size());
  for (std::size_t i = 0; i < us.size(); ++i) {
    f.width_ns[i] = us_to_ns(us[i]);
  }
  return f;
}

std::string temp_path(const char* name) {
  return std::string(::testing::TempDir()) + "/deckhand_" + name + "_" + std::to_string(::getpid());
}

using deckhand::test::slurp;

std::vector<test::LevelChange> parse_timeline(const std::string& csv) {
  std::vector<test::LevelChange> out;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,edge,t_ns,level");
  while (std::getline(in, line)) {
    long long frame = 0, edge = 0, t = 0;
    int level = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%lld,%lld,%lld,%d", &frame, &edge, &t, &level), 4) << line;
    out.push_back({static_cast<double>(t) / 1000.0, level});
  }
  return out;
}

TEST(FileEmitter, TimelineDecodesToTheChannels) {
  const std::string path = temp_path("timeline.csv");
  std::string error;
  PpmTiming timing;
  auto e = FileEmitter::open(path, timing, &error);
  ASSERT_TRUE(e) << error;
  const std::vector<double> us = {1500, 1234.567, 1000, 2000, 1750};
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(e->emit(frame_of(us), k * timing.period_ns), 0);
  }
  e.reset();
  const std::string csv = slurp(path);
  EXPECT_EQ(csv.rfind("frame,edge,t_ns,level\n0,0,0,1\n0,1,300000,0\n0,2,1500000,1\n", 0), 0u)
      << csv.substr(0, 80);
  const auto frames = test::decode_ppm(parse_timeline(csv), false, 5 * 22500.0);
  ASSERT_EQ(frames.size(), 5u);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_DOUBLE_EQ(frames[k].start_us, 22500.0 * static_cast<double>(k));
    ASSERT_EQ(frames[k].channels_us.size(), us.size());
    for (std::size_t i = 0; i < us.size(); ++i) {
      EXPECT_NEAR(frames[k].channels_us[i], us[i], 1e-9);
    }
  }
  std::remove(path.c_str());
}

TEST(FileEmitter, OpenFailureNamesThePath) {
  std::string error;
  EXPECT_FALSE(FileEmitter::open("/nonexistent-dir/x.csv", PpmTiming{}, &error));
  EXPECT_NE(error.find("/nonexistent-dir/x.csv"), std::string::npos);
}

struct SocketPair {
  int daemon = -1;
  int device = -1;
  SocketPair() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
    daemon = fds[0];
    device = fds[1];
    ::fcntl(device, F_SETFL, O_NONBLOCK);
  }
  ~SocketPair() { ::close(device); }
  std::vector<std::uint8_t> drain() const {
    std::vector<std::uint8_t> out;
    std::uint8_t buf[512];
    ssize_t n;
    while ((n = ::read(device, buf, sizeof buf)) > 0) {
      out.insert(out.end(), buf, buf + n);
    }
    return out;
  }
};

std::vector<std::vector<std::uint8_t>> messages(const std::vector<std::uint8_t>& bytes) {
  ppmlink_decoder d;
  ppmlink_decoder_reset(&d);
  std::vector<std::vector<std::uint8_t>> out;
  for (std::uint8_t b : bytes) {
    if (ppmlink_decoder_feed(&d, b) == PPMLINK_FEED_FRAME) {
      EXPECT_EQ(ppmlink_check(d.buf, d.len), PPMLINK_OK);
      out.emplace_back(d.buf, d.buf + d.len);
      ppmlink_decoder_consumed(&d);
    }
  }
  return out;
}

TEST(EncoderEmitter, ConfigUntilAcknowledgedThenChannels) {
  SocketPair sp;
  std::string why;
  const auto link = EncoderLink::make_config(default_ppm_config(), &why);
  ASSERT_TRUE(link) << why;
  EncoderEmitter e(std::make_unique<FdStream>(sp.daemon), *link);
  const ChannelFrame f = frame_of({1500, 1500, 1000, 1500, 1000, 1000, 1500, 1500});
  for (int k = 0; k < 25; ++k) {
    ASSERT_EQ(e.emit(f, 0), 0);
    e.poll();
  }
  auto msgs = messages(sp.drain());
  int configs = 0, channels = 0;
  for (const auto& m : msgs) {
    configs += m[0] == PPMLINK_MSG_CONFIG;
    channels += m[0] == PPMLINK_MSG_CHANNELS;
  }
  EXPECT_EQ(configs, 3) << "frames 0, 10, 20 while unacknowledged";
  EXPECT_EQ(channels, 25);
  // Sequence numbers run on across message types.
  for (std::size_t i = 1; i < msgs.size(); ++i) {
    EXPECT_EQ(static_cast<std::uint8_t>(msgs[i][1]), static_cast<std::uint8_t>(msgs[i - 1][1] + 1));
  }
  // The encoder acknowledges: no more CONFIG.
  ppmlink_status s{};
  s.version = PPMLINK_VERSION;
  s.state = PPMLINK_STATE_RUNNING;
  s.config_crc = ppmlink_config_crc(&*link);
  s.frames_sent = 77;
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t framed[PPMLINK_MAX_FRAME];
  const std::size_t n = ppmlink_frame(msg, ppmlink_build_status(0, &s, msg), framed, sizeof framed);
  ASSERT_EQ(::write(sp.device, framed, n), static_cast<ssize_t>(n));
  e.poll();
  EXPECT_TRUE(e.stats().encoder_configured);
  EXPECT_EQ(e.stats().encoder_frames_sent, 77u);
  for (int k = 0; k < 30; ++k) {
    ASSERT_EQ(e.emit(f, 0), 0);
  }
  for (const auto& m : messages(sp.drain())) {
    EXPECT_EQ(m[0], PPMLINK_MSG_CHANNELS);
  }
  EXPECT_EQ(e.stats().frames, 55u);
}

// A stream that "reconnects" on demand, as SerialStream does after an unplug.
class ReconnectingStream final : public ByteStream {
 public:
  explicit ReconnectingStream(std::vector<std::uint8_t>& out) : out_(out) {}
  ssize_t write_some(std::span<const std::uint8_t> b) noexcept override {
    out_.insert(out_.end(), b.begin(), b.end());
    return static_cast<ssize_t>(b.size());
  }
  ssize_t read_some(std::span<std::uint8_t> b) noexcept override {
    const std::size_t n = std::min(b.size(), in.size());
    std::copy_n(in.begin(), n, b.begin());
    in.erase(in.begin(), in.begin() + static_cast<std::ptrdiff_t>(n));
    return static_cast<ssize_t>(n);
  }
  std::uint64_t generation() const noexcept override { return generation_value; }
  std::vector<std::uint8_t> in;
  std::uint64_t generation_value = 1;

 private:
  std::vector<std::uint8_t>& out_;
};

TEST(EncoderEmitter, ReconfiguresAtOnceAfterAReconnection) {
  std::string why;
  const auto link = EncoderLink::make_config(default_ppm_config(), &why);
  ASSERT_TRUE(link) << why;
  std::vector<std::uint8_t> wire;
  auto s = std::make_unique<ReconnectingStream>(wire);
  ReconnectingStream* stream = s.get();
  EncoderEmitter e(std::move(s), *link);
  const ChannelFrame f = frame_of({1500, 1500, 1000, 1500, 1000, 1000, 1500, 1500});
  ppmlink_status st{};
  st.version = PPMLINK_VERSION;
  st.state = PPMLINK_STATE_RUNNING;
  st.config_crc = ppmlink_config_crc(&*link);
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t framed[PPMLINK_MAX_FRAME];
  const std::size_t n =
      ppmlink_frame(msg, ppmlink_build_status(0, &st, msg), framed, sizeof framed);
  stream->in.assign(framed, framed + n);
  ASSERT_EQ(e.emit(f, 0), 0);
  e.poll();
  ASSERT_TRUE(e.stats().encoder_configured);
  wire.clear();
  ASSERT_EQ(e.emit(f, 0), 0);
  ASSERT_EQ(messages(wire).size(), 1u);
  stream->generation_value = 2;  // unplugged and back: the encoder has reset
  wire.clear();
  ASSERT_EQ(e.emit(f, 0), 0);
  const auto msgs = messages(wire);
  ASSERT_EQ(msgs.size(), 2u);
  EXPECT_EQ(msgs[0][0], PPMLINK_MSG_CONFIG);
  EXPECT_EQ(msgs[1][0], PPMLINK_MSG_CHANNELS);
  EXPECT_FALSE(e.stats().encoder_configured);
}

// Records each set() with the time it happened.
class RecordingLine final : public GpioLine {
 public:
  struct Set {
    std::int64_t t_ns;
    int level;
  };
  explicit RecordingLine(std::vector<Set>& out) : out_(out) {}
  int set(int level) noexcept override {
    if (out_.size() < out_.capacity()) {
      out_.push_back({monotonic_ns(), level});
    }
    return 0;
  }

 private:
  std::vector<Set>& out_;
};

TEST(GpioEmitter, EdgesInOrderNeverEarlyAndMeasured) {
  std::vector<RecordingLine::Set> sets;
  sets.reserve(1000);
  PpmTiming timing;
  GpioEmitter e(std::make_unique<RecordingLine>(sets), timing, 100'000);
  const ChannelFrame f = frame_of({1500, 1100, 1900, 1000});
  std::int64_t start = monotonic_ns() + 1'000'000;
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(e.emit(f, start), 0);
    start += timing.period_ns;
  }
  ASSERT_EQ(sets.size(), 30u);
  PpmFrameEdges expect;
  std::int64_t t0 = start - 3 * timing.period_ns;
  for (int k = 0; k < 3; ++k) {
    make_ppm_edges(f, timing, t0 + k * timing.period_ns, expect);
    for (int i = 0; i < 10; ++i) {
      const auto& got = sets[static_cast<std::size_t>(10 * k + i)];
      EXPECT_EQ(got.level, expect.edges[static_cast<std::size_t>(i)].level);
      EXPECT_GE(got.t_ns, expect.edges[static_cast<std::size_t>(i)].t_ns) << "edge set early";
    }
  }
  const EmitterStats st = e.stats();
  EXPECT_EQ(st.edge_error.count(), 30u);
  EXPECT_GE(st.edge_error.min_ns(), 0);
  EXPECT_EQ(st.frames, 3u);
}

TEST(GpioChipLine, MissingChipIsAClearError) {
  std::string error;
  EXPECT_FALSE(GpioChipLine::open("/dev/gpiochip-none", 3, 0, &error));
  EXPECT_NE(error.find("/dev/gpiochip-none line 3"), std::string::npos);
}

}  // namespace
}  // namespace deckhand
