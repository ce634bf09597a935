#include "dronecan/candump_log.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>

namespace deckhand::dronecan {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

}  // namespace

std::string format_cansend_arg(const CanFrame& f) {
  char buf[64];
  int n = f.extended ? std::snprintf(buf, sizeof buf, "%08" PRIX32 "#", f.id)
                     : std::snprintf(buf, sizeof buf, "%03" PRIX32 "#", f.id);
  for (std::uint8_t i = 0; i < f.len && i < 8; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
  return std::string(buf, static_cast<std::size_t>(n));
}

std::string format_candump_line(const CanFrame& f, double t_s, std::string_view iface) {
  char head[64];
  std::snprintf(head, sizeof head, "(%.6f) ", t_s);
  return std::string(head) + std::string(iface) + " " + format_cansend_arg(f);
}

std::optional<CanFrame> parse_candump_line(std::string_view line, std::string& error) {
  const auto fail = [&](std::size_t col, const char* what) -> std::optional<CanFrame> {
    error = "column " + std::to_string(col + 1) + ": " + what;
    return std::nullopt;
  };
  std::size_t p = 0;
  if (p >= line.size() || line[p] != '(') {
    return fail(p, "expected '(' timestamp");
  }
  const std::size_t close = line.find(')', p);
  if (close == std::string_view::npos) {
    return fail(p, "unterminated timestamp");
  }
  p = close + 1;
  while (p < line.size() && line[p] == ' ')
    ++p;
  const std::size_t iface_end = line.find(' ', p);
  if (iface_end == std::string_view::npos || iface_end == p) {
    return fail(p, "expected interface name");
  }
  p = iface_end + 1;
  const std::size_t hash = line.find('#', p);
  if (hash == std::string_view::npos) {
    return fail(p, "expected ID#DATA");
  }
  const std::size_t id_len = hash - p;
  if (id_len != 3 && id_len != 8) {
    return fail(p, "CAN ID must have 3 (standard) or 8 (extended) hex digits");
  }
  CanFrame f;
  f.extended = id_len == 8;
  for (std::size_t i = p; i < hash; ++i) {
    const int v = hex_value(line[i]);
    if (v < 0) {
      return fail(i, "bad hex digit in CAN ID");
    }
    f.id = (f.id << 4) | static_cast<std::uint32_t>(v);
  }
  if ((f.extended && f.id > 0x1FFFFFFFu) || (!f.extended && f.id > 0x7FFu)) {
    return fail(p, "CAN ID out of range");
  }
  p = hash + 1;
  if (p < line.size() && line[p] == 'R') {
    return fail(p, "remote frames are not used by DroneCAN");
  }
  std::size_t end = p;
  while (end < line.size() && line[end] != ' ' && line[end] != '\r' && line[end] != '\n')
    ++end;
  if ((end - p) % 2 != 0) {
    return fail(end, "odd number of hex digits in data");
  }
  if ((end - p) / 2 > 8) {
    return fail(p, "more than 8 data bytes (CAN FD is not supported)");
  }
  for (std::size_t i = p; i < end; i += 2) {
    const int hi = hex_value(line[i]);
    const int lo = hex_value(line[i + 1]);
    if (hi < 0 || lo < 0) {
      return fail(hi < 0 ? i : i + 1, "bad hex digit in data");
    }
    f.data[f.len++] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  const std::string stamp(line.substr(1, close - 1));
  char* stamp_end = nullptr;
  const double t_s = std::strtod(stamp.c_str(), &stamp_end);
  // int64 nanoseconds hold ±292 years; a log stamp outside [0, 9e9) s is not a time.
  if (stamp.empty() || stamp_end != stamp.c_str() + stamp.size() || !(t_s >= 0.0 && t_s < 9e9)) {
    return fail(1, "timestamp is not a number of seconds in [0, 9e9)");
  }
  f.t_ns = static_cast<std::int64_t>(t_s * 1e9);
  return f;
}

}  // namespace deckhand::dronecan
