// MIP parser and IMU-data decoder on arbitrary bytes in arbitrary splits.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "imu/mip_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deckhand::imu;
  mip::Parser parser;
  mip::DecodeStats stats;
  std::size_t packet_bytes = 0;
  std::size_t pos = 0;
  std::size_t step = size > 0 ? 1 + data[0] % 64 : 1;
  while (pos < size) {
    const std::size_t n = step < size - pos ? step : size - pos;
    parser.feed({data + pos, n}, [&](const mip::Packet& p, std::size_t end) {
      if (end > n || p.bytes.size() < 6 || !mip::fields_consistent(p.payload))
        std::abort();
      packet_bytes += p.bytes.size();
      mip::DecodedData d;
      if (mip::decode_imu_data(p, d, stats)) {
        if (!d.sample.accel_B_m_s2.allFinite() || !d.sample.gyro_B_rad_s.allFinite()) {
          std::abort();  // non-finite values must be rejected, never passed on
        }
      }
      (void)mip::ack_code(p, 0x01);
      (void)mip::imu_base_rate(p);
    });
    pos += n;
    step = 1 + (step * 5 + 1) % 64;
  }
  if (parser.stats().bytes != size)
    std::abort();
  if (parser.stats().skipped_bytes + packet_bytes > size)
    std::abort();
  return 0;
}
