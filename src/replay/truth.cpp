#include "replay/truth.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include "replay/sidecars.h"

namespace deckhand::replay {
namespace {

constexpr std::string_view kHeader = "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg";

std::string_view strip_cr(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) {
    s.remove_suffix(1);
  }
  return s;
}

// The field at `i` (0-based) of a comma-separated line, or nullopt when there are fewer.
std::optional<std::string_view> field(std::string_view line, int i) {
  for (int k = 0; k < i; ++k) {
    const auto c = line.find(',');
    if (c == std::string_view::npos) {
      return std::nullopt;
    }
    line.remove_prefix(c + 1);
  }
  return line.substr(0, line.find(','));
}

bool parse_double(std::string_view s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc{} && r.ptr == s.data() + s.size() && std::isfinite(v);
}

// Angle difference in degrees, wrapped to (−180, 180].
double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) {
    d -= 360.0;
  } else if (d <= -180.0) {
    d += 360.0;
  }
  return d;
}

}  // namespace

TruthFile parse_truth(const std::string& text, const std::string& name) {
  TruthFile out;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {
      end = text.size();
    }
    const std::string_view line = strip_cr(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    auto fail = [&](const std::string& msg) {
      out.error = InputError{name, line_no, -1, msg};
      return out;
    };
    if (line_no == 1) {
      if (line.substr(0, kHeader.size()) != kHeader ||
          (line.size() > kHeader.size() && line[kHeader.size()] != ',')) {
        return fail("header must start with '" + std::string(kHeader) + "'");
      }
      continue;
    }
    if (line.empty()) {
      continue;
    }
    TruthRow row;
    const auto f0 = field(line, 0);
    const auto r0 = std::from_chars(f0->data(), f0->data() + f0->size(), row.frame);
    if (r0.ec != std::errc{} || r0.ptr != f0->data() + f0->size()) {
      return fail("frame '" + std::string(*f0) + "' is not a non-negative integer");
    }
    for (int k = 0; k < 6; ++k) {
      const auto f = field(line, 2 + k);
      double& dst = k < 3 ? row.xyz_m[k] : row.rpy_deg[k - 3];
      if (!f || !parse_double(*f, dst)) {
        return fail("column " + std::to_string(3 + k) + " is missing or not a finite number");
      }
    }
    if (!out.rows.empty() && row.frame <= out.rows.back().frame) {
      return fail("frame " + std::to_string(row.frame) + " does not follow frame " +
                  std::to_string(out.rows.back().frame));
    }
    out.rows.push_back(row);
  }
  if (line_no == 0) {
    out.error = InputError{name, 0, -1, "empty file"};
  }
  return out;
}

TruthFile read_truth(const std::string& path) {
  std::string err;
  const auto text = read_text_file(path, &err);
  if (!text) {
    TruthFile t;
    t.error = InputError{path, 0, -1, err.substr(err.find(": ") + 2)};
    return t;
  }
  return parse_truth(*text, path);
}

void TruthComparison::add(std::uint64_t frame, const double xyz_m[3], const double rpy_deg[3]) {
  const auto& rows = truth_.rows;
  // Frames arrive in increasing order, so a forward cursor finds each row in O(1) amortised.
  while (cursor_ < rows.size() && rows[cursor_].frame < frame) {
    ++cursor_;
  }
  if (cursor_ >= rows.size() || rows[cursor_].frame != frame) {
    ++without_truth_;
    return;
  }
  const TruthRow& t = rows[cursor_];
  for (int k = 0; k < 6; ++k) {
    const double e =
        k < 3 ? xyz_m[k] - t.xyz_m[k] : angle_diff_deg(rpy_deg[k - 3], t.rpy_deg[k - 3]);
    sum_sq_[k] += e * e;
    max_[k] = std::max(max_[k], std::abs(e));
  }
  ++compared_;
}

TruthComparison::Figures TruthComparison::figures() const {
  Figures f;
  f.compared = compared_;
  f.without_truth = without_truth_;
  for (int k = 0; k < 6; ++k) {
    const double rmse = compared_ ? std::sqrt(sum_sq_[k] / static_cast<double>(compared_)) : 0.0;
    (k < 3 ? f.rmse_xyz_m[k] : f.rmse_rpy_deg[k - 3]) = rmse;
    (k < 3 ? f.max_xyz_m[k] : f.max_rpy_deg[k - 3]) = max_[k];
  }
  return f;
}

}  // namespace deckhand::replay
