#include "replay/sidecars.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace deckhand::replay {

std::string InputError::text() const {
  if (line > 0) {
    return file + ":" + std::to_string(line) + ": " + message;
  }
  if (byte_offset >= 0) {
    return file + ": byte offset " + std::to_string(byte_offset) + ": " + message;
  }
  return file + ": " + message;
}

std::optional<std::string> read_text_file(const std::string& path, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return std::nullopt;
  }
  std::string text;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    text.append(buf, n);
  }
  const bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) {
    *error = path + ": read error";
    return std::nullopt;
  }
  return text;
}

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  return s;
}

// Splits a CSV text into lines and fields; calls row(line_no, fields) for each non-header line.
// Trailing blank lines are fine; a blank line followed by data is an error.
class CsvLines {
 public:
  CsvLines(const std::string& text, std::string name) : text_(text), name_(std::move(name)) {}

  // Returns false (with *err) at the first problem; `fn` returns an error message or "".
  template <typename Fn>
  bool each(std::string_view header, std::size_t fields, Fn&& fn, std::optional<InputError>* err) {
    std::size_t pos = 0;
    std::int64_t line_no = 0;
    std::int64_t blank_at = 0;
    bool header_seen = false;
    std::string_view parts[16];
    while (pos < text_.size()) {
      std::size_t end = text_.find('\n', pos);
      if (end == std::string::npos) {
        end = text_.size();
      }
      const std::string_view line = trim(std::string_view(text_).substr(pos, end - pos));
      pos = end + 1;
      ++line_no;
      if (line.empty()) {
        if (blank_at == 0) {
          blank_at = line_no;
        }
        continue;
      }
      if (blank_at != 0) {
        *err = InputError{name_, blank_at, -1, "blank line inside the data"};
        return false;
      }
      if (!header_seen) {
        if (line != header) {
          *err = InputError{name_, line_no, -1,
                            "expected the header '" + std::string(header) + "', found '" +
                                std::string(line.substr(0, 60)) + "'"};
          return false;
        }
        header_seen = true;
        continue;
      }
      std::size_t n = 0, start = 0;
      for (std::size_t i = 0; i <= line.size(); ++i) {
        if (i == line.size() || line[i] == ',') {
          if (n < 16) {
            parts[n] = trim(line.substr(start, i - start));
          }
          ++n;
          start = i + 1;
        }
      }
      if (n != fields) {
        *err = InputError{
            name_, line_no, -1,
            "expected " + std::to_string(fields) + " fields, found " + std::to_string(n)};
        return false;
      }
      const std::string msg = fn(line_no, parts);
      if (!msg.empty()) {
        *err = InputError{name_, line_no, -1, msg};
        return false;
      }
    }
    if (!header_seen) {
      *err = InputError{name_, 0, -1,
                        "empty file (expected the header '" + std::string(header) + "')"};
      return false;
    }
    return true;
  }

 private:
  const std::string& text_;
  std::string name_;
};

template <typename T>
bool parse_int(std::string_view s, T* v) {
  if (s.empty()) {
    return false;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(std::string_view s, double* v) {
  if (s.empty()) {
    return false;
  }
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

}  // namespace

TimestampFile parse_timestamps(const std::string& text, const std::string& name) {
  TimestampFile out;
  CsvLines csv(text, name);
  csv.each(
      "frame,t_ns", 2,
      [&](std::int64_t, const std::string_view* f) -> std::string {
        FrameStamp s;
        if (!parse_int(f[0], &s.frame)) {
          return "frame '" + std::string(f[0]) + "' is not a non-negative integer";
        }
        if (!parse_int(f[1], &s.t_ns)) {
          return "t_ns '" + std::string(f[1]) + "' is not an integer (nanoseconds)";
        }
        if (!out.rows.empty()) {
          const FrameStamp& p = out.rows.back();
          if (s.frame <= p.frame) {
            return "frame " + std::to_string(s.frame) + " does not follow frame " +
                   std::to_string(p.frame) + " (frame numbers must increase)";
          }
          if (s.t_ns <= p.t_ns) {
            return "t_ns " + std::to_string(s.t_ns) + " is not after the previous row's " +
                   std::to_string(p.t_ns);
          }
        }
        out.rows.push_back(s);
        return "";
      },
      &out.error);
  return out;
}

ImuFile parse_imu(const std::string& text, const std::string& name) {
  ImuFile out;
  CsvLines csv(text, name);
  static const char* const kCols[7] = {"t_ns", "gx", "gy", "gz", "ax", "ay", "az"};
  csv.each(
      "t_ns,gx,gy,gz,ax,ay,az", 7,
      [&](std::int64_t, const std::string_view* f) -> std::string {
        ImuSample s;
        if (!parse_int(f[0], &s.t_ns)) {
          return "t_ns '" + std::string(f[0]) + "' is not an integer (nanoseconds)";
        }
        double v[6];
        for (int i = 0; i < 6; ++i) {
          if (!parse_double(f[i + 1], &v[i])) {
            return std::string(kCols[i + 1]) + " '" + std::string(f[i + 1]) +
                   "' is not a finite number";
          }
          const double limit = i < 3 ? 50.0 : 400.0;
          if (std::abs(v[i]) > limit) {
            return std::string(kCols[i + 1]) + " = " + std::string(f[i + 1]) + " is beyond ±" +
                   (i < 3 ? "50 rad/s (degrees instead of radians?)"
                          : "400 m/s² (g instead of m/s², or a column mix-up?)");
          }
        }
        s.gyro_rad_s = Vec3(v[0], v[1], v[2]);
        s.accel_m_s2 = Vec3(v[3], v[4], v[5]);
        if (!out.samples.empty() && s.t_ns <= out.samples.back().t_ns) {
          return "t_ns " + std::to_string(s.t_ns) + " is not after the previous sample's " +
                 std::to_string(out.samples.back().t_ns);
        }
        out.samples.push_back(s);
        return "";
      },
      &out.error);
  return out;
}

TimestampFile read_timestamps(const std::string& path) {
  std::string err;
  const auto text = read_text_file(path, &err);
  if (!text) {
    TimestampFile f;
    f.error = InputError{path, 0, -1, err.substr(path.size() + 2)};
    return f;
  }
  return parse_timestamps(*text, path);
}

ImuFile read_imu(const std::string& path) {
  std::string err;
  const auto text = read_text_file(path, &err);
  if (!text) {
    ImuFile f;
    f.error = InputError{path, 0, -1, err.substr(path.size() + 2)};
    return f;
  }
  return parse_imu(*text, path);
}

}  // namespace deckhand::replay
