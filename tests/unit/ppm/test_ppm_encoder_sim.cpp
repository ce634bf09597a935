// The PPM-encoder firmware, run cycle-accurately in simavr and driven by the daemon's own
// EncoderEmitter: channel values to ±0.5 µs, frame period, separator, channel count, polarity,
// failsafe timing in both modes, recovery after garbage, and the STATUS counters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "avr_sim.h"
#include "drivers/ppm/encoder_emitter.h"
#include "firmware/ppm-encoder/ppm_link.h"
#include "ppm_decode.h"
#include "rc/encoder_link.h"

namespace deckhand {
namespace {

using test::AvrSim;
using test::decode_ppm;
using test::DecodedFrame;
using test::LevelChange;

// The daemon's byte stream, wired into the simulated UART.
class SimStream final : public ByteStream {
 public:
  explicit SimStream(AvrSim& sim) : sim_(sim) {}
  ssize_t write_some(std::span<const std::uint8_t> bytes) noexcept override {
    last_delivered_ = sim_.send(bytes);
    return static_cast<ssize_t>(bytes.size());
  }
  ssize_t read_some(std::span<std::uint8_t> out) noexcept override {
    const std::vector<std::uint8_t> got = sim_.take_uart_output();
    pending_.insert(pending_.end(), got.begin(), got.end());
    const std::size_t n = std::min(out.size(), pending_.size());
    std::copy_n(pending_.begin(), n, out.begin());
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return static_cast<ssize_t>(n);
  }
  std::uint64_t last_delivered() const { return last_delivered_; }

 private:
  AvrSim& sim_;
  std::vector<std::uint8_t> pending_;
  std::uint64_t last_delivered_ = 0;
};

PpmConfig base_config(int channels, double period_us) {
  PpmConfig c = default_ppm_config();
  c.channel_count = channels;
  c.channels.assign(static_cast<std::size_t>(channels), PpmChannelLimits{});
  c.mode_channel = -1;
  c.arm_channel = -1;
  c.frame_period_us = period_us;
  c.failsafe_timeout_ms = 100;
  c.status_every_frames = 5;
  c.failsafe_mode = PpmFailsafeMode::kHold;
  for (int i = 0; i < channels; ++i) {
    c.channels[static_cast<std::size_t>(i)].failsafe_us = 1100.0 + 50.0 * i;
  }
  return c;
}

ChannelFrame frame_of(const std::vector<double>& us) {
  ChannelFrame f;
  f.count = static_cast<int>(us.size());
  for (std::size_t i = 0; i < us.size(); ++i) {
    f.width_ns[i] = us_to_ns(us[i]);
  }
  return f;
}

class EncoderSim : public ::testing::Test {
 protected:
  void start(const PpmConfig& c) {
    config_ = c;
    std::string why;
    auto link = EncoderLink::make_config(c, &why);
    ASSERT_TRUE(link.has_value()) << why;
    auto stream = std::make_unique<SimStream>(sim_);
    stream_ = stream.get();
    emitter_ = std::make_unique<EncoderEmitter>(std::move(stream), *link);
    sim_.run_for_us(kBootUs);
  }
  static constexpr double kBootUs = 5000.0;
  // Calls the emitter every `interval_us` (the daemon's PPM thread) until `until_us`.
  void drive(const ChannelFrame& f, double until_us, double interval_us = 20000.0) {
    while (AvrSim::cycles_to_us(sim_.cycle()) + interval_us <= until_us) {
      ASSERT_EQ(emitter_->emit(f, 0), 0);
      last_sent_us_ = AvrSim::cycles_to_us(stream_->last_delivered());
      sim_.run_for_us(interval_us);
      emitter_->poll();
    }
    sim_.run_until(AvrSim::us_to_cycles(until_us));
    emitter_->poll();
  }
  void idle_until(double until_us) {
    while (AvrSim::cycles_to_us(sim_.cycle()) < until_us) {
      sim_.run_for_us(std::min(20000.0, until_us - AvrSim::cycles_to_us(sim_.cycle())));
      emitter_->poll();
    }
  }
  std::vector<LevelChange> changes() const {
    std::vector<LevelChange> out;
    for (const test::PinEdge& e : sim_.edges()) {
      out.push_back({AvrSim::cycles_to_us(e.cycle), e.level});
    }
    return out;
  }
  std::vector<DecodedFrame> frames() const {
    return decode_ppm(changes(), config_.polarity == PpmPolarity::kIdleHigh,
                      AvrSim::cycles_to_us(sim_.cycle()));
  }
  const ppmlink_status& status() const { return emitter_->link().status(); }

  AvrSim sim_{PPM_ENCODER_ELF};
  PpmConfig config_;
  SimStream* stream_ = nullptr;
  std::unique_ptr<EncoderEmitter> emitter_;
  double last_sent_us_ = 0.0;
};

void expect_frame(const DecodedFrame& f, const std::vector<double>& us, double separator_us) {
  ASSERT_EQ(f.channels_us.size(), us.size()) << "frame at " << f.start_us << " us";
  for (std::size_t i = 0; i < us.size(); ++i) {
    EXPECT_NEAR(f.channels_us[i], us[i], 0.5)
        << "channel " << i + 1 << " of frame at " << f.start_us << " us";
  }
  ASSERT_EQ(f.pulses_us.size(), us.size() + 1);
  for (double p : f.pulses_us) {
    EXPECT_NEAR(p, separator_us, 0.5) << "separator in frame at " << f.start_us << " us";
  }
}

bool frame_matches(const DecodedFrame& f, const std::vector<double>& us) {
  if (f.channels_us.size() != us.size()) {
    return false;
  }
  for (std::size_t i = 0; i < us.size(); ++i) {
    if (std::fabs(f.channels_us[i] - us[i]) > 0.5) {
      return false;
    }
  }
  return true;
}

TEST_F(EncoderSim, EveryChannelWithinHalfMicrosecondAtTheFramePeriod) {
  start(base_config(8, 22500.0));
  // Values off the 0.5 µs grid round to the nearest tick (≤ 0.25 µs away).
  const std::vector<double> us = {1000.0, 1234.3, 1500.0, 1750.75, 2000.0, 1111.1, 1888.8, 1500.2};
  drive(frame_of(us), 600000.0);
  const auto fr = frames();
  ASSERT_GE(fr.size(), 20u);
  for (const DecodedFrame& f : fr) {
    expect_frame(f, us, 300.0);
  }
  for (std::size_t i = 1; i < fr.size(); ++i) {
    EXPECT_NEAR(fr[i].start_us - fr[i - 1].start_us, 22500.0, 0.5);
  }
  EXPECT_TRUE(emitter_->link().encoder_configured());
  EXPECT_EQ(status().state, PPMLINK_STATE_RUNNING);
  EXPECT_EQ(status().bad_packets, 0);
  EXPECT_EQ(status().rejected, 0);
  EXPECT_EQ(status().lost, 0);
  // The encoder's own count agrees with what went out on the pin (a report lags ≤ 5 frames).
  EXPECT_LE(status().frames_sent, fr.size() + 1);
  EXPECT_GE(status().frames_sent + 6, fr.size());
}

TEST_F(EncoderSim, NewValuesTakeEffectOnAFrameBoundary) {
  start(base_config(8, 22500.0));
  const std::vector<double> a = {1500, 1500, 1000, 1500, 1000, 1000, 1500, 1500};
  const std::vector<double> b = {1600, 1400, 1300, 1700, 2000, 1900, 1200, 1100};
  drive(frame_of(a), 300000.0);
  const double b_start = AvrSim::cycles_to_us(sim_.cycle());
  drive(frame_of(b), 600000.0);
  const auto fr = frames();
  std::size_t na = 0, nb = 0;
  double first_b = 0.0;
  for (const DecodedFrame& f : fr) {
    if (frame_matches(f, a)) {
      EXPECT_EQ(nb, 0u) << "an old frame after the new values at " << f.start_us;
      ++na;
    } else if (frame_matches(f, b)) {
      if (nb++ == 0) {
        first_b = f.start_us;
      }
    } else {
      ADD_FAILURE() << "frame at " << f.start_us << " us is neither the old nor the new values";
    }
  }
  EXPECT_GT(na, 5u);
  EXPECT_GT(nb, 5u);
  // The packet takes ~2 ms on the wire; the frame after the next sync gap carries it.
  EXPECT_GT(first_b, b_start);
  EXPECT_LT(first_b, b_start + 2 * 22500.0 + 3000.0);
}

struct Shape {
  int channels;
  double period_us;
  double separator_us;
};
class EncoderSimShapes : public EncoderSim, public ::testing::WithParamInterface<Shape> {};

TEST_P(EncoderSimShapes, ChannelCountPeriodAndSeparator) {
  const Shape s = GetParam();
  PpmConfig c = base_config(s.channels, s.period_us);
  c.separator_us = s.separator_us;
  start(c);
  std::vector<double> us;
  for (int i = 0; i < s.channels; ++i) {
    us.push_back(1000.0 + 1000.0 * i / (s.channels - 1));
  }
  drive(frame_of(us), 500000.0);
  const auto fr = frames();
  ASSERT_GE(fr.size(), 10u);
  for (const DecodedFrame& f : fr) {
    expect_frame(f, us, s.separator_us);
  }
  for (std::size_t i = 1; i < fr.size(); ++i) {
    EXPECT_NEAR(fr[i].start_us - fr[i - 1].start_us, s.period_us, 0.5);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, EncoderSimShapes,
                         ::testing::Values(Shape{4, 20000.0, 400.0}, Shape{12, 30000.0, 300.0},
                                           Shape{6, 16000.0, 250.0}));

TEST_F(EncoderSim, IdleHighPolarityInvertsTheTrain) {
  PpmConfig c = base_config(8, 22500.0);
  c.polarity = PpmPolarity::kIdleHigh;
  start(c);
  const std::vector<double> us = {1100, 1200, 1300, 1400, 1600, 1700, 1800, 1900};
  drive(frame_of(us), 400000.0);
  const auto fr = frames();
  ASSERT_GE(fr.size(), 10u);
  for (const DecodedFrame& f : fr) {
    expect_frame(f, us, 300.0);
  }
  ASSERT_FALSE(sim_.edges().empty());
  EXPECT_EQ(sim_.edges().back().level, 1) << "the line idles high between frames";
  // Read with the wrong sense, the "pulses" are the long idle stretches, not separators.
  const auto wrong = decode_ppm(changes(), false, AvrSim::cycles_to_us(sim_.cycle()));
  ASSERT_FALSE(wrong.empty());
  for (const DecodedFrame& f : wrong) {
    ASSERT_FALSE(f.pulses_us.empty());
    EXPECT_GT(f.pulses_us.front(), 500.0);
  }
}

TEST_F(EncoderSim, FailsafeHoldSendsFailsafeValuesAfterTheTimeout) {
  const PpmConfig c = base_config(8, 22500.0);
  start(c);
  const std::vector<double> us = {1900, 1900, 1900, 1900, 1900, 1900, 1900, 1900};
  drive(frame_of(us), 300000.0);
  const double t_last = last_sent_us_;
  idle_until(700000.0);
  std::vector<double> fs;
  for (int i = 0; i < 8; ++i) {
    fs.push_back(1100.0 + 50.0 * i);
  }
  const auto fr = frames();
  double first_fs = -1.0;
  for (const DecodedFrame& f : fr) {
    if (frame_matches(f, fs)) {
      if (first_fs < 0) {
        first_fs = f.start_us;
      }
    } else {
      EXPECT_TRUE(frame_matches(f, us)) << "frame at " << f.start_us;
      EXPECT_LT(first_fs, 0.0) << "normal frame after failsafe at " << f.start_us;
    }
  }
  ASSERT_GT(first_fs, 0.0) << "no failsafe frame";
  // The first frame starting ≥ timeout after the last packet carries the failsafe values;
  // allow the packet's decode latency (< 0.5 ms) on top of one frame of granularity.
  EXPECT_GE(first_fs, t_last + 100000.0);
  EXPECT_LT(first_fs, t_last + 100000.0 + 22500.0 + 500.0);
  for (std::size_t i = 1; i < fr.size(); ++i) {
    EXPECT_NEAR(fr[i].start_us - fr[i - 1].start_us, 22500.0, 0.5) << "train keeps its rhythm";
  }
  EXPECT_EQ(status().state, PPMLINK_STATE_FAILSAFE_HOLD);
  EXPECT_EQ(status().failsafe_events, 1);

  // Recovery: the next packet puts the daemon's values back.
  const std::vector<double> back = {1500, 1500, 1000, 1500, 1500, 1500, 1500, 1500};
  const double t_back = AvrSim::cycles_to_us(sim_.cycle());
  drive(frame_of(back), 900000.0);
  const auto after = frames();
  ASSERT_FALSE(after.empty());
  EXPECT_TRUE(frame_matches(after.back(), back));
  for (const DecodedFrame& f : after) {
    if (f.start_us > t_back + 2 * 22500.0) {
      EXPECT_TRUE(frame_matches(f, back)) << "frame at " << f.start_us;
    }
  }
  EXPECT_EQ(status().state, PPMLINK_STATE_RUNNING);
}

TEST_F(EncoderSim, FailsafeStopStopsTheTrainAndRestarts) {
  PpmConfig c = base_config(8, 22500.0);
  c.failsafe_mode = PpmFailsafeMode::kStop;
  start(c);
  const std::vector<double> us = {1500, 1500, 1000, 1500, 1200, 1800, 1500, 1500};
  drive(frame_of(us), 300000.0);
  const double t_last = last_sent_us_;
  idle_until(800000.0);
  const auto fr = frames();
  ASSERT_FALSE(fr.empty());
  for (const DecodedFrame& f : fr) {
    expect_frame(f, us, 300.0);
  }
  // Last frame: the last one starting before timeout; nothing on the pin after it.
  const double last_start = fr.back().start_us;
  EXPECT_LT(last_start, t_last + 100000.0 + 500.0);
  EXPECT_GE(last_start + 22500.0, t_last + 100000.0);
  const double last_edge = AvrSim::cycles_to_us(sim_.edges().back().cycle);
  EXPECT_LT(last_edge, last_start + 22500.0);
  EXPECT_EQ(sim_.edges().back().level, 0) << "stopped at the idle level";
  EXPECT_EQ(status().state, PPMLINK_STATE_FAILSAFE_STOP);
  EXPECT_EQ(status().failsafe_events, 1);

  drive(frame_of(us), 1000000.0);
  const auto again = frames();
  ASSERT_GT(again.size(), fr.size() + 5);
  for (const DecodedFrame& f : again) {
    expect_frame(f, us, 300.0);
  }
  EXPECT_EQ(status().state, PPMLINK_STATE_RUNNING);
}

TEST_F(EncoderSim, RecoversAfterGarbageWithoutAGlitch) {
  start(base_config(8, 22500.0));
  const std::vector<double> a = {1500, 1500, 1000, 1500, 1000, 1000, 1500, 1500};
  const std::vector<double> b = {1250, 1750, 1100, 1900, 1300, 1600, 1400, 1800};
  drive(frame_of(a), 300000.0);
  // 400 bytes of noise with a fixed seed (zeros included, so some look like frames).
  std::mt19937 rng(12345);
  std::vector<std::uint8_t> noise(400);
  for (auto& byte : noise) {
    byte = static_cast<std::uint8_t>(rng() & 0xFFu);
  }
  sim_.send(noise);
  const double after_noise = AvrSim::cycles_to_us(sim_.send({}));
  sim_.run_until(AvrSim::us_to_cycles(after_noise));
  emitter_->poll();
  const double b_start = AvrSim::cycles_to_us(sim_.cycle());
  drive(frame_of(b), 700000.0);
  const auto fr = frames();
  double first_b = -1.0;
  for (const DecodedFrame& f : fr) {
    const bool is_a = frame_matches(f, a);
    const bool is_b = frame_matches(f, b);
    EXPECT_TRUE(is_a || is_b) << "a malformed frame at " << f.start_us << " us";
    if (is_b && first_b < 0) {
      first_b = f.start_us;
    }
    if (is_a) {
      EXPECT_LT(first_b, 0.0);
    }
  }
  for (std::size_t i = 1; i < fr.size(); ++i) {
    EXPECT_NEAR(fr[i].start_us - fr[i - 1].start_us, 22500.0, 0.5);
  }
  // The first good packet after the noise is accepted.
  ASSERT_GT(first_b, 0.0);
  EXPECT_LT(first_b, b_start + 2 * 22500.0 + 3000.0);
  EXPECT_GT(status().bad_packets, 0);
  EXPECT_EQ(status().state, PPMLINK_STATE_RUNNING);
}

// Raw packets, built with the shared codec, that the daemon's driver would never send.
std::vector<std::uint8_t> raw_channels(std::uint8_t seq, std::vector<std::uint16_t> ticks) {
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t out[PPMLINK_MAX_FRAME];
  const std::size_t n =
      ppmlink_build_channels(seq, ticks.data(), static_cast<std::uint8_t>(ticks.size()), msg);
  const std::size_t m = ppmlink_frame(msg, n, out, sizeof out);
  return {out, out + m};
}

TEST_F(EncoderSim, CountsBadAndRejectedPacketsAndKeepsTheGoodValues) {
  start(base_config(4, 20000.0));
  const std::vector<double> us = {1500, 1500, 1000, 1500};
  drive(frame_of(us), 200000.0);
  // Three packets with a corrupted byte (kept non-zero so COBS framing survives: CRC fails).
  for (int k = 0; k < 3; ++k) {
    auto p = raw_channels(static_cast<std::uint8_t>(200 + k), {3000, 3000, 3000, 3000});
    p[5] = static_cast<std::uint8_t>(p[5] == 0x55 ? 0x56 : 0x55);
    sim_.send(p);
  }
  // Two out-of-range packets (100 µs) and one with the wrong channel count.
  sim_.send(raw_channels(210, {200, 3000, 3000, 3000}));
  sim_.send(raw_channels(211, {3000, 3000, 3000, 9000}));
  sim_.send(raw_channels(212, {3000, 3000, 3000}));
  sim_.run_for_us(10000.0);
  drive(frame_of(us), 400000.0);
  EXPECT_EQ(status().bad_packets, 3);
  EXPECT_EQ(status().rejected, 3);
  const auto fr = frames();
  ASSERT_GT(fr.size(), 10u);
  for (const DecodedFrame& f : fr) {
    expect_frame(f, us, 300.0);
  }
}

TEST_F(EncoderSim, SilentUntilConfigured) {
  start(base_config(4, 20000.0));
  // CHANNELS without CONFIG: refused, and the pin never leaves high impedance.
  for (int k = 0; k < 10; ++k) {
    sim_.send(raw_channels(static_cast<std::uint8_t>(k), {3000, 3000, 2000, 3000}));
    sim_.run_for_us(20000.0);
  }
  std::uint8_t msg[PPMLINK_MAX_MESSAGE];
  std::uint8_t out[PPMLINK_MAX_FRAME];
  const std::size_t n = ppmlink_frame(msg, ppmlink_build_status_request(50, msg), out, sizeof out);
  sim_.send({out, n});
  sim_.run_for_us(20000.0);
  emitter_->poll();
  EXPECT_TRUE(sim_.edges().empty()) << "the pin was driven before any CONFIG";
  ASSERT_TRUE(emitter_->link().has_status());
  EXPECT_EQ(status().state, PPMLINK_STATE_UNCONFIGURED);
  EXPECT_EQ(status().rejected, 10);
  EXPECT_EQ(status().last_error, PPMLINK_ERR_NOT_CONFIGURED);
  EXPECT_FALSE(emitter_->link().encoder_configured());
}

}  // namespace
}  // namespace deckhand
