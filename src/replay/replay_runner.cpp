#include "replay/replay_runner.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "config/daemon_config.h"
#include "geometry/camera_file.h"
#include "replay/estimator_factory.h"
#include "replay/pose_csv.h"
#include "replay/raw_dump.h"
#include "replay/sidecars.h"
#include "targets/target_file.h"

namespace deckhand::replay {

namespace {

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) {
      std::fclose(f);
    }
  }
};

StageStats stats_of(std::string name, std::vector<std::int64_t> ns) {
  StageStats s;
  s.name = std::move(name);
  if (ns.empty()) {
    return s;
  }
  double sum = 0;
  for (auto v : ns) {
    sum += static_cast<double>(v);
  }
  s.mean_us = sum / static_cast<double>(ns.size()) * 1e-3;
  const std::size_t k = (ns.size() * 99) / 100;
  std::nth_element(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(std::min(k, ns.size() - 1)),
                   ns.end());
  s.p99_us = static_cast<double>(ns[std::min(k, ns.size() - 1)]) * 1e-3;
  s.max_us = static_cast<double>(*std::max_element(ns.begin(), ns.end())) * 1e-3;
  return s;
}

}  // namespace

ReplaySummary run_replay(const ReplayOptions& o) {
  ReplaySummary sum;
  CameraFile camera = load_camera_file(o.camera_path);
  if (o.size) {
    camera.model.set_size(o.size->first, o.size->second);
  }
  if (o.pixel_format) {
    camera.model.set_pixel_format(*o.pixel_format);
  }
  const TargetFile target = load_target_file(o.target_path);
  EstimatorSettings est_settings;
  if (o.config_path) {
    TomlDocument doc = TomlDocument::load(*o.config_path);
    TableReader root = doc.root();
    est_settings = read_estimator_settings(root);
    (void)read_daemon_config(root);  // validates everything else (unknown keys are errors)
  }
  std::unique_ptr<PoseEstimator> estimator = make_estimator(camera, target, est_settings);
  sum.estimator = std::string(estimator->name());
  sum.width = camera.model.width();
  sum.height = camera.model.height();
  sum.format = camera.model.pixel_format();

  const std::size_t frame_bytes = deckhand::frame_bytes(sum.format, sum.width, sum.height);
  RawDumpReader dump(o.dump_path, frame_bytes);
  sum.frames_in_dump = dump.frame_count();
  if (dump.frame_count() == 0) {
    sum.error = dump.error() ? *dump.error() : InputError{o.dump_path, 0, -1, "no frames"};
    return sum;
  }

  // Sidecars: the first fault limits how many frames run.
  std::uint64_t limit = dump.frame_count();
  std::optional<InputError> limit_error;
  bool count_mismatch = false;  // the sidecar is fine, it just does not match the dump
  auto limit_to = [&](std::uint64_t n, const InputError& e, bool mismatch = false) {
    if (!limit_error || n < limit) {
      limit = std::min(limit, n);
      limit_error = e;
      count_mismatch = mismatch;
    }
  };
  std::optional<TimestampFile> ts;
  const std::string ts_path = o.dump_path + ".ts.csv";
  if (file_exists(ts_path)) {
    ts = read_timestamps(ts_path);
    sum.timestamps_from_file = true;
    if (ts->error) {
      limit_to(ts->rows.size(), *ts->error);
    } else if (ts->rows.size() < dump.frame_count()) {
      limit_to(ts->rows.size(),
               InputError{ts_path, 0, -1,
                          std::to_string(ts->rows.size()) + " timestamps for " +
                              std::to_string(dump.frame_count()) + " frames in " + o.dump_path},
               true);
    } else if (ts->rows.size() > dump.frame_count()) {
      limit_to(dump.frame_count(),
               InputError{ts_path, static_cast<std::int64_t>(dump.frame_count()) + 2, -1,
                          "more timestamps than the dump's " + std::to_string(dump.frame_count()) +
                              " frames"},
               true);
    }
  }
  const double fps = o.fps.value_or(30.0);
  sum.fps_used = ts ? 0.0 : fps;
  auto frame_time = [&](std::uint64_t i) -> std::int64_t {
    if (ts) {
      return ts->rows[i].t_ns;
    }
    return std::llround(static_cast<double>(i) * (1e9 / fps));
  };
  const std::string imu_path = o.dump_path + ".imu.csv";
  if (file_exists(imu_path)) {
    const ImuFile imu = read_imu(imu_path);
    sum.imu_samples = imu.samples.size();
    if (imu.samples.size() >= 2) {
      const double span = static_cast<double>(imu.samples.back().t_ns - imu.samples.front().t_ns);
      sum.imu_rate_hz = span > 0 ? (imu.samples.size() - 1) * 1e9 / span : 0.0;
    }
    if (imu.error) {
      // Frames after the last good sample would need the samples that were lost.
      std::uint64_t n = 0;
      const std::int64_t last = imu.samples.empty() ? INT64_MIN : imu.samples.back().t_ns;
      const std::uint64_t avail = ts ? std::min<std::uint64_t>(limit, ts->rows.size()) : limit;
      while (n < avail && frame_time(n) <= last) {
        ++n;
      }
      limit_to(n, *imu.error);
    }
  }

  std::unique_ptr<std::FILE, FileCloser> out(std::fopen(o.out_path.c_str(), "wb"));
  if (!out) {
    throw std::runtime_error(o.out_path + ": cannot create: " + std::strerror(errno));
  }
  static char outbuf[1 << 16];
  std::setvbuf(out.get(), outbuf, _IOFBF, sizeof outbuf);
  PoseCsvWriter writer(out.get(), estimator->extra_column_names(), estimator->stage_names(),
                       o.timing_columns);
  writer.header();

  const auto stages = estimator->stage_names();
  std::vector<std::vector<std::int64_t>> stage_ns(stages.size());
  std::vector<std::int64_t> total_ns;
  for (auto& v : stage_ns) {
    v.reserve(limit);
  }
  total_ns.reserve(limit);
  std::vector<std::uint8_t> buffer(frame_bytes);
  const ImageView view = make_view(buffer, sum.format, sum.width, sum.height);
  for (std::uint64_t i = 0; i < limit; ++i) {
    if (!dump.next(buffer)) {
      limit_to(i, dump.error() ? *dump.error() : InputError{o.dump_path, 0, -1, "read failed"});
      break;
    }
    const std::uint64_t frame_no = ts ? ts->rows[i].frame : i;
    const VisionMeasurement m = estimator->process(view, frame_no, frame_time(i));
    writer.row(m);
    ++sum.frames_processed;
    sum.frames_ok += m.ok() ? 1 : 0;
    std::int64_t tot = 0;
    for (std::size_t k = 0; k < stages.size(); ++k) {
      stage_ns[k].push_back(m.stage_ns[k]);
      tot += m.stage_ns[k];
    }
    total_ns.push_back(tot);
  }
  if (std::fflush(out.get()) != 0 || !writer.ok()) {
    throw std::runtime_error(o.out_path + ": write failed: " + std::strerror(errno));
  }
  for (std::size_t k = 0; k < stages.size(); ++k) {
    sum.stages.push_back(stats_of(std::string(stages[k]), std::move(stage_ns[k])));
  }
  sum.stages.push_back(stats_of("total", std::move(total_ns)));
  // A cut-off dump explains a timestamp count that does not match, so it is the one reported.
  if (limit_error && !(count_mismatch && dump.error())) {
    sum.error = limit_error;
  } else if (dump.error()) {
    sum.error = dump.error();  // the trailing partial frame
  }
  return sum;
}

std::string format_summary(const ReplaySummary& s, const std::string& out_path) {
  char line[256];
  std::string t;
  std::snprintf(line, sizeof line, "replay: %llu of %llu frames (%dx%d %s), estimator %s\n",
                static_cast<unsigned long long>(s.frames_processed),
                static_cast<unsigned long long>(s.frames_in_dump), s.width, s.height,
                std::string(to_string(s.format)).c_str(), s.estimator.c_str());
  t += line;
  const double rate = s.frames_processed ? 100.0 * s.frames_ok / s.frames_processed : 0.0;
  std::snprintf(line, sizeof line, "  pose measured in %llu frames (%.1f %%), lost %llu\n",
                static_cast<unsigned long long>(s.frames_ok), rate,
                static_cast<unsigned long long>(s.frames_processed - s.frames_ok));
  t += line;
  if (s.timestamps_from_file) {
    t += "  timestamps from .ts.csv\n";
  } else {
    std::snprintf(line, sizeof line, "  timestamps frame x 1/%.3f s (no .ts.csv)\n", s.fps_used);
    t += line;
  }
  if (s.imu_samples > 0) {
    std::snprintf(line, sizeof line,
                  "  imu: %zu samples, %.1f Hz, validated (no EKF in this build to fuse them)\n",
                  s.imu_samples, s.imu_rate_hz);
    t += line;
  }
  t += "  stage        mean_us    p99_us    max_us\n";
  for (const auto& st : s.stages) {
    std::snprintf(line, sizeof line, "  %-10s %9.1f %9.1f %9.1f\n", st.name.c_str(), st.mean_us,
                  st.p99_us, st.max_us);
    t += line;
  }
  t += "  wrote " + out_path + "\n";
  return t;
}

}  // namespace deckhand::replay
