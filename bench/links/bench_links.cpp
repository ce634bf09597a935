// Parser and codec throughput for the IMU and DroneCAN links (docs/performance.md, "Links").
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "dronecan/node.h"
#include "imu/device_clock.h"
#include "imu/gx1_protocol.h"
#include "imu/mip_protocol.h"

namespace deckhand {
namespace {

std::vector<std::uint8_t> gx1_stream(int packets, int garbage_every) {
  std::vector<std::uint8_t> s;
  std::mt19937 rng(1);
  imu::gx1::DeviceState st;
  st.accel_B_m_s2 = Vec3(0.1, 0.2, -9.8);
  for (int i = 0; i < packets; ++i) {
    std::uint8_t p[23];
    imu::gx1::encode_euler_accel_rate(st, {}, static_cast<std::uint16_t>(i), p);
    s.insert(s.end(), p, p + 23);
    if (garbage_every > 0 && i % garbage_every == 0) {
      for (int k = 0; k < 8; ++k)
        s.push_back(static_cast<std::uint8_t>(rng()));
    }
  }
  return s;
}

void BM_Gx1ParseAndConvert(benchmark::State& state) {
  const auto stream = gx1_stream(1000, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    imu::gx1::Parser parser;
    int n = 0;
    parser.feed(stream, [&](const imu::gx1::Packet& p, std::size_t) {
      imu::ImuSample s;
      n += imu::gx1::to_sample(p, {}, s) ? 1 : 0;
    });
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_Gx1ParseAndConvert)->Arg(0)->Arg(5);

void BM_MipParseAndDecode(benchmark::State& state) {
  const imu::mip::FormatEntry fmt[] = {{imu::mip::kFieldScaledAccel, 1},
                                       {imu::mip::kFieldScaledGyro, 1},
                                       {imu::mip::kFieldQuaternion, 1},
                                       {imu::mip::kFieldEuler, 1},
                                       {imu::mip::kFieldInternalTimestamp, 1}};
  std::vector<std::uint8_t> stream;
  imu::mip::DeviceData d;
  for (int i = 0; i < 1000; ++i) {
    imu::mip::Buffer b;
    d.ticks = static_cast<std::uint32_t>(i);
    const std::size_t n = imu::mip::encode_imu_data(d, fmt, b);
    stream.insert(stream.end(), b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  }
  for (auto _ : state) {
    imu::mip::Parser parser;
    imu::mip::DecodeStats stats;
    int n = 0;
    parser.feed(stream, [&](const imu::mip::Packet& p, std::size_t) {
      imu::mip::DecodedData out;
      n += imu::mip::decode_imu_data(p, out, stats) ? 1 : 0;
    });
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_MipParseAndDecode);

void BM_DeviceClockUpdate(benchmark::State& state) {
  imu::DeviceClock clock(imu::DeviceClockConfig{});
  std::uint64_t k = 0;
  std::int64_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(clock.update(k & 0xFFFF, t));
    k += 2;
    t += 13'107'200 + static_cast<std::int64_t>(k % 997) * 1000;
  }
}
BENCHMARK(BM_DeviceClockUpdate);

void BM_DroneCanRangeTransfer(benchmark::State& state) {
  dronecan::RangeMeasurement m;
  m.reading = dronecan::RangeReading::kValidRange;
  m.range_m = 1.5;
  std::uint8_t payload[dronecan::kRangeMeasurementBytes];
  dronecan::encode_range_measurement(m, payload);
  dronecan::CanFrame frames[dronecan::kMaxFramesPerTransfer];
  const std::size_t nf =
      dronecan::encode_message_transfer({20, dronecan::kRangeMeasurementId, 9},
                                        dronecan::kRangeMeasurementSignature, 0, payload, frames);
  dronecan::DroneCanNode node(dronecan::CanConfig{}, 0);
  for (auto _ : state) {
    dronecan::RangeMeasurement out;
    bool got = false;
    for (std::size_t i = 0; i < nf; ++i)
      got = node.on_frame(frames[i], out) || got;
    benchmark::DoNotOptimize(got);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DroneCanRangeTransfer);

}  // namespace
}  // namespace deckhand
