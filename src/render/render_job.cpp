#include "render/render_job.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/toml_reader.h"
#include "render/pose_math.h"
#include "render/random.h"

namespace deckhand::render {
namespace {

constexpr const char* kColumns[] = {"frame", "t_ns",     "x_m",       "y_m",
                                    "z_m",   "roll_deg", "pitch_deg", "yaw_deg"};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell =
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) {
      cell.remove_prefix(1);
    }
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) {
      cell.remove_suffix(1);
    }
    out.push_back(cell);
    if (comma == std::string_view::npos) {
      return out;
    }
    start = comma + 1;
  }
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw ConfigError(source + ":" + std::to_string(line) + ": " + what);
}

double parse_double(std::string_view cell, const std::string& source, std::size_t line,
                    const char* column) {
  const std::string s(cell);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) {
    fail(source, line, std::string("column ") + column + ": '" + s + "' is not a finite number");
  }
  return v;
}

std::int64_t parse_int(std::string_view cell, const std::string& source, std::size_t line,
                       const char* column, bool non_negative) {
  const std::string s(cell);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || (non_negative && v < 0)) {
    fail(source, line,
         std::string("column ") + column + ": '" + s + "' is not " +
             (non_negative ? "a non-negative integer" : "an integer"));
  }
  return v;
}

std::string format_fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// A file written under a temporary name and renamed into place by commit().
class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (f_ == nullptr) {
      throw std::runtime_error(tmp_ + ": cannot create: " + std::strerror(errno));
    }
  }
  ~AtomicFile() {
    if (f_ != nullptr) {
      std::fclose(f_);
      std::remove(tmp_.c_str());
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const void* data, std::size_t n) {
    if (std::fwrite(data, 1, n, f_) != n) {
      throw std::runtime_error(tmp_ + ": write failed: " + std::strerror(errno));
    }
  }
  void write(const std::string& s) { write(s.data(), s.size()); }
  void commit() {
    const int rc = std::fclose(f_);
    f_ = nullptr;
    if (rc != 0 || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      std::remove(tmp_.c_str());
      throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
    }
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

void append_px(std::string& row, const Vec2& px) {
  if (std::isfinite(px.x()) && std::isfinite(px.y())) {
    row += "," + format_fixed(px.x(), 4) + "," + format_fixed(px.y(), 4);
  } else {
    row += ",,";
  }
}

}  // namespace

Pose TrajectorySample::target_from_body() const {
  return pose_from_xyz_rpy_deg(x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg);
}

Trajectory parse_trajectory_csv(std::string_view text, const std::string& source) {
  Trajectory t;
  t.source = source;
  std::size_t line_no = 0;
  bool header_seen = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? text.npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    if (line.find_first_not_of(" \t") == std::string_view::npos || line.front() == '#') {
      continue;
    }
    const auto cells = split(line);
    if (!header_seen) {
      for (std::size_t i = 0; i < 8; ++i) {
        if (i >= cells.size() || cells[i] != kColumns[i]) {
          fail(source, line_no,
               "header must start with frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg "
               "(column " +
                   std::to_string(i + 1) + " is '" +
                   (i < cells.size() ? std::string(cells[i]) : std::string()) + "')");
        }
      }
      header_seen = true;
      continue;
    }
    if (cells.size() < 8) {
      fail(source, line_no, "expected at least 8 columns, found " + std::to_string(cells.size()));
    }
    TrajectorySample s;
    s.frame = static_cast<std::uint64_t>(parse_int(cells[0], source, line_no, "frame", true));
    s.t_ns = parse_int(cells[1], source, line_no, "t_ns", false);
    s.x_m = parse_double(cells[2], source, line_no, "x_m");
    s.y_m = parse_double(cells[3], source, line_no, "y_m");
    s.z_m = parse_double(cells[4], source, line_no, "z_m");
    s.roll_deg = parse_double(cells[5], source, line_no, "roll_deg");
    s.pitch_deg = parse_double(cells[6], source, line_no, "pitch_deg");
    s.yaw_deg = parse_double(cells[7], source, line_no, "yaw_deg");
    if (!t.samples.empty()) {
      const TrajectorySample& prev = t.samples.back();
      if (s.frame <= prev.frame) {
        fail(source, line_no,
             "frame " + std::to_string(s.frame) + " does not follow frame " +
                 std::to_string(prev.frame));
      }
      if (s.t_ns <= prev.t_ns) {
        fail(source, line_no,
             "t_ns " + std::to_string(s.t_ns) + " is not after the previous " +
                 std::to_string(prev.t_ns));
      }
    }
    t.samples.push_back(s);
  }
  if (!header_seen) {
    fail(source, line_no, "empty trajectory (no header)");
  }
  if (t.samples.empty()) {
    fail(source, line_no, "trajectory has a header but no rows");
  }
  return t;
}

Trajectory load_trajectory_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(path + ": cannot open trajectory");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_trajectory_csv(ss.str(), path);
}

Pose trajectory_pose_at(const Trajectory& trajectory, std::int64_t t_ns) {
  const auto& s = trajectory.samples;
  if (s.size() < 2) {
    throw std::invalid_argument("trajectory_pose_at needs two samples");
  }
  // The segment [i, i + 1] holding t (the first or last one when t is outside).
  const auto after =
      std::upper_bound(s.begin(), s.end(), t_ns,
                       [](std::int64_t t, const TrajectorySample& x) { return t < x.t_ns; });
  std::size_t i = static_cast<std::size_t>(after - s.begin());
  i = i == 0 ? 0 : i - 1;
  i = std::min(i, s.size() - 2);
  const double u =
      static_cast<double>(t_ns - s[i].t_ns) / static_cast<double>(s[i + 1].t_ns - s[i].t_ns);
  return interpolate(s[i].target_from_body(), s[i + 1].target_from_body(), u);
}

std::string truth_csv_header(const TargetFile& target) {
  std::string h = "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,time_samples,saturated";
  if (target.is_moire()) {
    for (char id : {'A', 'B', 'C', 'D', 'E'}) {
      const std::string l(1, id);
      h += ',';
      h += l;
      h += "_u_px,";
      h += l;
      h += "_v_px";
    }
    for (char id : {'A', 'B', 'C', 'D', 'E'}) {
      const std::string l(1, id);
      h += ',';
      h += l;
      h += "_centroid_u_px,";
      h += l;
      h += "_centroid_v_px";
    }
  } else {
    h += ",h_occluded_fraction";
    for (int i = 0; i < 12; ++i) {
      h += ",c" + std::to_string(i) + "_u_px,c" + std::to_string(i) + "_v_px";
    }
  }
  return h + "\n";
}

RenderJobSummary run_render_job(const RenderJob& job,
                                const std::function<void(std::size_t)>& progress) {
  const auto& samples = job.trajectory.samples;
  if (samples.empty()) {
    throw std::invalid_argument("render job: empty trajectory");
  }
  Renderer renderer(job.camera, job.target);
  std::vector<std::uint8_t> frame(renderer.frame_bytes());
  AtomicFile dump(job.out_path);
  AtomicFile ts(job.out_path + ".ts.csv");
  AtomicFile truth(job.out_path + ".truth.csv");
  std::optional<DepthRenderer> depth;
  std::optional<AtomicFile> depth_dump, depth_ts;
  DepthRenderRequest depth_req;
  std::vector<std::uint16_t> depth_frame;
  std::vector<std::uint8_t> depth_bytes;
  if (job.depth_camera) {
    const auto* h = std::get_if<HMarkerTarget>(&job.target.target);
    if (h == nullptr) {
      throw std::invalid_argument("render job: depth frames are rendered for H-1 decks only, " +
                                  job.target.source + " is not one");
    }
    depth.emplace(*job.depth_camera);
    depth_dump.emplace(job.out_path + ".depth");
    depth_ts.emplace(job.out_path + ".depth.ts.csv");
    depth_ts->write(std::string("frame,t_ns\n"));
    depth_req.mount = job.base.mount;
    depth_req.scene = job.depth_scene;
    depth_req.scene.marker = *h;
    depth_frame.resize(job.depth_camera->frame_bytes() / 2);
    depth_bytes.resize(job.depth_camera->frame_bytes());
  }
  ts.write(std::string("frame,t_ns\n"));
  truth.write(truth_csv_header(job.target));
  const std::int64_t half_exposure_ns =
      static_cast<std::int64_t>(std::llround(0.5e9 * job.camera.sensor.exposure_s));
  RenderJobSummary summary;
  RenderRequest req = job.base;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrajectorySample& s = samples[k];
    req.target_from_body = s.target_from_body();
    req.target_from_body_end.reset();
    if (job.motion_blur && samples.size() >= 2) {
      req.target_from_body_end = trajectory_pose_at(job.trajectory, s.t_ns + half_exposure_ns);
    }
    req.seed = mix64(job.base.seed ^ (s.frame * 0x9e3779b97f4a7c15ull));
    const RenderStats st = renderer.render_into(req, frame);
    dump.write(frame.data(), frame.size());
    ts.write(std::to_string(s.frame) + "," + std::to_string(s.t_ns) + "\n");
    std::string row = std::to_string(s.frame) + "," + std::to_string(s.t_ns) + "," +
                      format_fixed(s.x_m, 6) + "," + format_fixed(s.y_m, 6) + "," +
                      format_fixed(s.z_m, 6) + "," + format_fixed(s.roll_deg, 6) + "," +
                      format_fixed(s.pitch_deg, 6) + "," + format_fixed(s.yaw_deg, 6) + "," +
                      std::to_string(st.time_samples) + "," + std::to_string(st.saturated_values);
    if (job.target.is_moire()) {
      for (const Vec2& p : st.light_px) {
        append_px(row, p);
      }
      for (const Vec2& p : st.light_centroid_px) {
        append_px(row, p);
      }
    } else {
      row += "," + format_fixed(st.h_occluded_fraction, 6);
      for (const Vec2& p : st.h_corner_px) {
        append_px(row, p);
      }
    }
    truth.write(row + "\n");
    if (depth) {
      depth_req.target_from_body = req.target_from_body;
      depth_req.seed = mix64(req.seed ^ 0xd1b54a32d192ed03ull);
      (void)depth->render_into(depth_req, depth_frame);
      for (std::size_t i = 0; i < depth_frame.size(); ++i) {  // little-endian on every host
        depth_bytes[2 * i] = static_cast<std::uint8_t>(depth_frame[i] & 0xffu);
        depth_bytes[2 * i + 1] = static_cast<std::uint8_t>(depth_frame[i] >> 8);
      }
      depth_dump->write(depth_bytes.data(), depth_bytes.size());
      depth_ts->write(std::to_string(s.frame) + "," + std::to_string(s.t_ns) + "\n");
    }
    summary.frames += 1;
    summary.bytes += frame.size();
    summary.saturated_values += st.saturated_values;
    if (progress) {
      progress(summary.frames);
    }
  }
  dump.commit();
  ts.commit();
  truth.commit();
  if (depth) {
    depth_dump->commit();
    depth_ts->commit();
  }
  return summary;
}

}  // namespace deckhand::render
