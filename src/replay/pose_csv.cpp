#include "replay/pose_csv.h"

#include <cmath>

#include "vision/moire/det_linalg.h"

namespace deckhand::replay {

void append_fixed(std::string* out, double v, int decimals) {
  if (!std::isfinite(v)) {
    return;
  }
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string_view s(buf, static_cast<std::size_t>(n));
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string_view::npos) {
    s.remove_prefix(1);  // "-0.000" → "0.000"
  }
  out->append(s);
}

int decimals_for(std::string_view c) {
  auto ends = [&](std::string_view suf) {
    return c.size() >= suf.size() && c.substr(c.size() - suf.size()) == suf;
  };
  if (ends("_m")) {
    return 6;
  }
  if (ends("_deg")) {
    return 5;
  }
  if (ends("_rad")) {
    return 6;
  }
  if (ends("_px")) {
    return 3;
  }
  if (ends("_us")) {
    return 1;
  }
  return 0;
}

PoseCsvWriter::PoseCsvWriter(std::FILE* out, std::span<const std::string_view> extra_columns,
                             std::span<const std::string_view> stage_names, bool timings)
    : out_(out), timings_(timings) {
  for (auto c : extra_columns) {
    extra_.emplace_back(c);
    extra_decimals_.push_back(decimals_for(c));
  }
  for (auto s : stage_names) {
    stages_.emplace_back(s);
  }
}

void PoseCsvWriter::header() {
  line_ =
      "frame,t_ns,status,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,flags,sx_m,sy_m,sz_m,"
      "sroll_deg,spitch_deg,syaw_deg";
  for (const auto& c : extra_) {
    line_ += ',';
    line_ += c;
  }
  if (timings_) {
    for (const auto& s : stages_) {
      line_ += ",t_" + s + "_us";
    }
  }
  line_ += '\n';
  ok_ = ok_ && std::fputs(line_.c_str(), out_) >= 0;
}

void PoseCsvWriter::row(const VisionMeasurement& m) {
  line_.clear();
  line_ += std::to_string(m.frame);
  line_ += ',';
  line_ += std::to_string(m.t_capture_ns);
  line_ += ',';
  line_ += to_string(m.status);
  const bool ok = m.ok();
  double pose[6] = {NAN, NAN, NAN, NAN, NAN, NAN};
  double sig[6] = {NAN, NAN, NAN, NAN, NAN, NAN};
  if (ok) {
    const EulerZyx e = moire::det_euler_from_rotation(m.target_from_body.R);
    pose[0] = m.target_from_body.p.x();
    pose[1] = m.target_from_body.p.y();
    pose[2] = m.target_from_body.p.z();
    pose[3] = rad_to_deg(e.roll_rad);
    pose[4] = rad_to_deg(e.pitch_rad);
    pose[5] = rad_to_deg(e.yaw_rad);
    for (int i = 0; i < 6; ++i) {
      const double s = std::sqrt(m.covariance(i, i));
      sig[i] = i < 3 ? s : rad_to_deg(s);
    }
  }
  for (int i = 0; i < 6; ++i) {
    line_ += ',';
    append_fixed(&line_, pose[i], i < 3 ? 6 : 5);
  }
  char flags[16];
  std::snprintf(flags, sizeof flags, ",0x%08x", m.flags);
  line_ += flags;
  for (int i = 0; i < 6; ++i) {
    line_ += ',';
    append_fixed(&line_, sig[i], i < 3 ? 6 : 5);
  }
  for (std::size_t i = 0; i < extra_.size() && i < m.extra.size(); ++i) {
    line_ += ',';
    append_fixed(&line_, m.extra[i], extra_decimals_[i]);
  }
  if (timings_) {
    for (std::size_t i = 0; i < stages_.size() && i < m.stage_ns.size(); ++i) {
      line_ += ',';
      append_fixed(&line_, static_cast<double>(m.stage_ns[i]) * 1e-3, 1);
    }
  }
  line_ += '\n';
  ok_ = ok_ && std::fputs(line_.c_str(), out_) >= 0;
}

}  // namespace deckhand::replay
