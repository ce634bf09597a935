#include "telemetry/mavlink.h"

#include <algorithm>

namespace deckhand::telemetry {

std::uint16_t crc_mcrf4xx(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  for (std::uint8_t b : bytes) {
    std::uint8_t tmp = b ^ static_cast<std::uint8_t>(crc & 0xFF);
    tmp ^= static_cast<std::uint8_t>(tmp << 4);
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

StatusText StatusText::make(std::uint8_t severity, std::string_view text) {
  StatusText s;
  s.severity = severity;
  const std::size_t n = std::min(text.size(), s.text.size());
  std::copy_n(text.data(), n, s.text.data());
  return s;
}

std::string_view StatusText::view() const noexcept {
  const auto* end = std::find(text.begin(), text.end(), '\0');
  return {text.data(), static_cast<std::size_t>(end - text.begin())};
}

std::size_t MavlinkEncoder::frame(const MessageInfo& info, std::span<const std::uint8_t> payload,
                                  std::span<std::uint8_t> out) {
  // Trailing-zero truncation (MAVLink 2): the receiver zero-fills; one byte always stays.
  std::size_t len = payload.size();
  while (len > 1 && payload[len - 1] == 0) {
    --len;
  }
  const std::size_t total = 10 + len + 2;
  if (out.size() < total) {
    return 0;
  }
  out[0] = kMagicV2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat flags: unsigned
  out[3] = 0;  // compat flags
  out[4] = seq_;
  out[5] = sysid_;
  out[6] = compid_;
  out[7] = static_cast<std::uint8_t>(info.id & 0xFF);
  out[8] = static_cast<std::uint8_t>((info.id >> 8) & 0xFF);
  out[9] = static_cast<std::uint8_t>((info.id >> 16) & 0xFF);
  std::copy_n(payload.data(), len, out.data() + 10);
  std::uint16_t crc = crc_mcrf4xx(out.subspan(1, 9 + len));
  const std::uint8_t extra = info.crc_extra;
  crc = crc_mcrf4xx(std::span<const std::uint8_t>(&extra, 1), crc);
  out[10 + len] = static_cast<std::uint8_t>(crc & 0xFF);
  out[11 + len] = static_cast<std::uint8_t>(crc >> 8);
  ++seq_;
  return total;
}

}  // namespace deckhand::telemetry
