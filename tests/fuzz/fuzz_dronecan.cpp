// DroneCAN reassembly and decoding: the input is a sequence of frames
// (4 bytes ID little-endian, 1 byte length, up to 8 data bytes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "dronecan/node.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deckhand::dronecan;
  CanConfig config;
  DroneCanNode node(config, 0);
  std::size_t pos = 0;
  std::int64_t t = 0;
  while (pos + 5 <= size) {
    CanFrame f;
    f.id = (data[pos] | data[pos + 1] << 8 | data[pos + 2] << 16 |
            static_cast<std::uint32_t>(data[pos + 3]) << 24) &
           0x1FFFFFFFu;
    f.extended = (data[pos + 3] & 0x80) == 0;
    f.len = static_cast<std::uint8_t>(data[pos + 4] % 10);  // 9 is invalid on purpose
    pos += 5;
    for (std::uint8_t i = 0; i < f.len && i < 8 && pos < size; ++i)
      f.data[i] = data[pos++];
    t += 1'000'000 * (f.data[0] & 0x7);
    f.t_ns = t;
    RangeMeasurement m;
    if (node.on_frame(f, m) && !(std::isfinite(m.range_m) && m.range_m > 0))
      std::abort();
    CanFrame tx[4];
    node.poll_tx(t, tx);
  }
  return 0;
}
