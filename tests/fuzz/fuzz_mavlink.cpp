// MAVLink parser and decoder on arbitrary bytes in arbitrary splits: every frame passed on has a
// known message, a payload at least its full length and a consistent size; decoding any of them
// never fails; the byte accounting adds up.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <variant>

#include "telemetry/mavlink_decode.h"
#include "telemetry/mavlink_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deckhand::telemetry;
  MavlinkParser parser;
  std::size_t pos = 0;
  std::size_t step = size > 0 ? 1 + data[0] % 64 : 1;
  std::uint64_t frames = 0;
  while (pos < size) {
    const std::size_t n = step < size - pos ? step : size - pos;
    parser.feed({data + pos, n}, [&](const Frame& f) {
      const MessageInfo* info = message_info(f.msgid);
      if (info == nullptr || f.payload.size() < info->length || f.payload.size() < f.wire_length ||
          (f.version != 1 && f.version != 2)) {
        std::abort();
      }
      const Message m = decode(f);
      if (f.msgid != 2 && std::holds_alternative<std::monostate>(m)) {
        std::abort();  // a known message must decode (SYSTEM_TIME is known but not read)
      }
      ++frames;
    });
    pos += n;
    step = 1 + (step * 5 + 1) % 64;
  }
  if (parser.stats().bytes != size || parser.stats().frames != frames) {
    std::abort();
  }
  if (parser.pending() > kMaxWireFrameBytes * 2) {
    std::abort();
  }
  return 0;
}
