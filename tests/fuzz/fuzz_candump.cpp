// candump -L line parser: never crashes, and what it accepts formats back to an equal frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "dronecan/candump_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace deckhand::dronecan;
  std::string err;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  if (auto f = parse_candump_line(line, err)) {
    if (f->len > 8)
      std::abort();
    auto again = parse_candump_line(format_candump_line(*f, 1.0, "can0"), err);
    if (!again || !(*again == *f))
      std::abort();
  } else if (err.empty()) {
    std::abort();  // a rejection always says why
  }
  return 0;
}
