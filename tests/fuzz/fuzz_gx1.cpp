// 3DM-GX1 parser: arbitrary bytes in arbitrary splits; every packet converts without UB and the
// byte accounting holds.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "imu/gx1_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deckhand::imu;
  gx1::Parser parser;
  if (size > 0 && (data[0] & 1) != 0) {
    const std::uint8_t only[] = {gx1::kCmdEulerAccelRate, gx1::kCmdContinuous};
    parser.accept_only(only);
  }
  std::size_t packet_bytes = 0;
  std::size_t pos = 0;
  std::size_t step = size > 1 ? 1 + data[1] % 40 : 1;
  while (pos < size) {
    const std::size_t n = step < size - pos ? step : size - pos;
    parser.feed({data + pos, n}, [&](const gx1::Packet& p, std::size_t end) {
      if (end > n || p.word_count == 0)
        std::abort();
      packet_bytes += gx1::reply_length(p.command);
      ImuSample s;
      gx1::to_sample(p, gx1::Gains{}, s);
    });
    pos += n;
    step = 1 + (step * 7 + 3) % 40;
  }
  const auto& st = parser.stats();
  if (st.bytes != size)
    std::abort();
  if (st.skipped_bytes + packet_bytes > size)
    std::abort();
  return 0;
}
