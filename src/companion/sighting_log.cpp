#include "companion/sighting_log.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "core/clock.h"
#include "telemetry/landing_target.h"

namespace deckhand::companion {

namespace {

struct TrackPoint {
  Vec3 p_N;
  Mat3 R_NB;
};

// The truth at t, interpolated between the two SIM_STATEs around it (none outside the track or
// across a gap of more than 0.2 s).
std::optional<TrackPoint> track_at(const TruthTrack& track, std::int64_t t_ns) {
  const auto& v = track.items();
  const auto after =
      std::upper_bound(v.begin(), v.end(), t_ns,
                       [](std::int64_t t, const TruthTrackRecord& r) { return t < r.t_rx_ns; });
  if (after == v.begin() || after == v.end()) {
    return std::nullopt;
  }
  const TruthTrackRecord& b = *after;
  const TruthTrackRecord& a = *(after - 1);
  if (b.t_rx_ns - a.t_rx_ns > 200 * kNsPerMs || b.t_rx_ns <= a.t_rx_ns) {
    return std::nullopt;
  }
  const double u =
      static_cast<double>(t_ns - a.t_rx_ns) / static_cast<double>(b.t_rx_ns - a.t_rx_ns);
  const Mat3 Ra = rotation_from_euler(a.attitude);
  const Mat3 Rb = rotation_from_euler(b.attitude);
  const Eigen::AngleAxisd d(Ra.transpose() * Rb);
  TrackPoint p;
  p.p_N = a.p_N + u * (b.p_N - a.p_N);
  p.R_NB = Ra * Eigen::AngleAxisd(u * d.angle(), d.axis()).toRotationMatrix();
  return p;
}

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

struct Mean3 {
  Vec3 sum = Vec3::Zero(), sum2 = Vec3::Zero();
  std::size_t n = 0;
  void add(const Vec3& v) {
    sum += v;
    sum2 += v.cwiseProduct(v);
    ++n;
  }
  Vec3 mean() const { return n > 0 ? Vec3(sum / static_cast<double>(n)) : Vec3::Zero(); }
  Vec3 sd() const {
    if (n < 2) {
      return Vec3::Zero();
    }
    const Vec3 m = mean();
    return (sum2 / static_cast<double>(n) - m.cwiseProduct(m)).cwiseMax(0.0).cwiseSqrt();
  }
};

}  // namespace

void RecordingTap::on_pose(const VisionMeasurement& m) noexcept {
  PoseRecord r;
  r.frame = m.frame;
  r.t_capture_ns = m.t_capture_ns;
  r.t_pose_ns = monotonic_ns();
  r.t_B = telemetry::target_in_body(m.target_from_body);
  r.sigma_p = m.covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
  r.flags = m.flags;
  log_.append(r);
  if (next_ != nullptr) {
    next_->on_pose(m);
  }
}

LosAngles los_angles(const Vec3& t_B) noexcept {
  return {std::atan2(t_B(1), t_B(2)), -std::atan2(t_B(0), t_B(2))};
}

SightingSummary summarize_sightings(const FrameTruthLog& frames, const PoseLog& poses,
                                    const TruthTrack& track, const Vec3& target_N, double lag_s,
                                    double below_height_m) {
  std::unordered_map<std::uint64_t, const FrameTruthRecord*> by_seq;
  for (const FrameTruthRecord& f : frames.items()) {
    by_seq[f.sequence] = &f;
  }
  SightingSummary s;
  Mean3 angles, dB, implied, implied0;
  std::vector<double> latency;
  const auto lag_ns = static_cast<std::int64_t>(lag_s * 1e9);
  for (const PoseRecord& p : poses.items()) {
    const auto it = by_seq.find(p.frame);
    if (it == by_seq.end()) {
      continue;
    }
    const FrameTruthRecord& f = *it->second;
    if (below_height_m > 0 && -(f.p_N(2) - target_N(2)) > below_height_m) {
      continue;
    }
    const LosAngles a = los_angles(p.t_B), b = los_angles(f.t_B);
    angles.add(Vec3(wrap_pi(a.angle_x - b.angle_x), wrap_pi(a.angle_y - b.angle_y), 0.0) * 1e3);
    dB.add(p.t_B - f.t_B);
    latency.push_back(static_cast<double>(p.t_pose_ns - p.t_capture_ns) * 1e-9);
    if (const auto at = track_at(track, p.t_pose_ns - lag_ns)) {
      implied.add(at->p_N + at->R_NB * p.t_B - target_N);
    }
    implied0.add(f.p_N + rotation_from_euler(f.attitude) * p.t_B - target_N);
  }
  s.poses = angles.n;
  s.mean_dax_mrad = angles.mean()(0);
  s.mean_day_mrad = angles.mean()(1);
  s.sd_dax_mrad = angles.sd()(0);
  s.sd_day_mrad = angles.sd()(1);
  s.mean_dB_m = dB.mean();
  s.sd_dB_m = dB.sd();
  if (!latency.empty()) {
    double sum = 0;
    for (double l : latency) {
      sum += l;
    }
    s.mean_latency_s = sum / static_cast<double>(latency.size());
    std::nth_element(latency.begin(), latency.begin() + static_cast<long>(latency.size() / 2),
                     latency.end());
    s.p50_latency_s = latency[latency.size() / 2];
  }
  s.implied = implied.n;
  s.mean_implied_N_m = implied.mean();
  s.sd_implied_N_m = implied.sd();
  s.mean_implied_zero_lag_N_m = implied0.mean();
  return s;
}

std::string format_sighting_csv(const FrameTruthLog& frames, const PoseLog& poses,
                                const TruthTrack& track, const Vec3& target_N, double lag_s) {
  std::unordered_map<std::uint64_t, const FrameTruthRecord*> by_seq;
  for (const FrameTruthRecord& f : frames.items()) {
    by_seq[f.sequence] = &f;
  }
  std::string out =
      "frame,t_capture_ns,t_pose_ns,height_m,x_B_m,y_B_m,z_B_m,true_x_B_m,true_y_B_m,true_z_B_m,"
      "angle_x_rad,angle_y_rad,true_angle_x_rad,true_angle_y_rad,sx_m,sy_m,sz_m,flags,"
      "roll_rad,pitch_rad,yaw_rad,err_N_m,err_E_m,err_D_m,err0_N_m,err0_E_m,err0_D_m\n";
  const auto lag_ns = static_cast<std::int64_t>(lag_s * 1e9);
  for (const PoseRecord& p : poses.items()) {
    const auto it = by_seq.find(p.frame);
    if (it == by_seq.end()) {
      continue;
    }
    const FrameTruthRecord& f = *it->second;
    const LosAngles a = los_angles(p.t_B), b = los_angles(f.t_B);
    const auto at = track_at(track, p.t_pose_ns - lag_ns);
    const Vec3 err =
        at ? Vec3(at->p_N + at->R_NB * p.t_B - target_N) : Vec3::Constant(std::nan(""));
    const Vec3 err0 = f.p_N + rotation_from_euler(f.attitude) * p.t_B - target_N;
    append_int(out, static_cast<std::int64_t>(p.frame));
    out += ',';
    append_int(out, p.t_capture_ns);
    out += ',';
    append_int(out, p.t_pose_ns);
    for (const double v : {-(f.p_N(2) - target_N(2)),
                           p.t_B(0),
                           p.t_B(1),
                           p.t_B(2),
                           f.t_B(0),
                           f.t_B(1),
                           f.t_B(2),
                           a.angle_x,
                           a.angle_y,
                           b.angle_x,
                           b.angle_y,
                           p.sigma_p(0),
                           p.sigma_p(1),
                           p.sigma_p(2),
                           static_cast<double>(p.flags),
                           f.attitude.roll_rad,
                           f.attitude.pitch_rad,
                           f.attitude.yaw_rad,
                           err(0),
                           err(1),
                           err(2),
                           err0(0),
                           err0(1),
                           err0(2)}) {
      out += ',';
      if (std::isfinite(v)) {
        append_number(out, v);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace deckhand::companion
