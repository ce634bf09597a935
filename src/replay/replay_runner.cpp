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
#include "core/atomic_output.h"
#include "core/latency_histogram.h"
#include "geometry/camera_file.h"
#include "geometry/camera_plausibility.h"
#include "geometry/depth_camera.h"
#include "replay/estimator_factory.h"
#include "replay/pose_csv.h"
#include "replay/raw_dump.h"
#include "replay/sidecars.h"
#include "targets/target_file.h"
#include "vision/moire/det_linalg.h"

namespace deckhand::replay {

namespace {

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

StageStats stats_of(std::string name, const LatencyHistogram& h) {
  StageStats s;
  s.name = std::move(name);
  if (h.count() == 0) {
    return s;
  }
  s.mean_us = h.mean_ns() * 1e-3;
  s.p99_us = static_cast<double>(h.quantile_ns(0.99)) * 1e-3;
  s.max_us = static_cast<double>(h.max_ns()) * 1e-3;
  return s;
}

}  // namespace

std::string default_deck_out(const std::string& out_path) {
  const std::string ext = ".csv";
  if (out_path.size() > ext.size() &&
      out_path.compare(out_path.size() - ext.size(), ext.size(), ext) == 0) {
    return out_path.substr(0, out_path.size() - ext.size()) + ".deck.csv";
  }
  return out_path + ".deck.csv";
}

ReplaySummary run_replay(const ReplayOptions& o) {
  ReplaySummary sum;
  if (o.depth_path && o.loops > 1) {
    throw std::invalid_argument(
        "--depth and --loop do not go together (a soak replays one camera)");
  }
  if (o.depth_path && o.depth_camera_path.empty()) {
    throw std::invalid_argument("--depth needs --depth-camera (the depth camera's file)");
  }
  std::optional<DepthCamera> depth_camera;
  if (o.depth_path) {
    depth_camera = load_depth_camera_file(o.depth_camera_path);  // bad files fail before the run
  }
  CameraFile camera = load_camera_file(o.camera_path);
  if (o.size) {
    camera.model.set_size(o.size->first, o.size->second);
    // The file's intrinsics over another image size: refused when they cannot be a camera
    // there (a principal point outside a smaller image, say).
    if (const auto bad = check_camera_plausibility(camera.model)) {
      throw ConfigError("--size " + std::to_string(o.size->first) + "x" +
                        std::to_string(o.size->second) + ": " + o.camera_path + ": " + bad->table +
                        "." + bad->key + " " + bad->message);
    }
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
    if (sum.error->message.rfind("truncated frame 0", 0) == 0) {
      sum.error->message = "smaller than one " + std::to_string(sum.width) + "x" +
                           std::to_string(sum.height) + " " + std::string(to_string(sum.format)) +
                           " frame (" + std::to_string(frame_bytes) +
                           " bytes): wrong camera file, --size or --pixel-format?";
    }
    return sum;
  }

  // Sidecars: the first fault limits how many frames run.
  std::uint64_t limit = dump.frame_count();
  const bool partial_ok = o.allow_partial && dump.only_partial_tail();
  if (partial_ok) {
    sum.ignored_tail_bytes = dump.trailing_bytes();
  }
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
    } else if (partial_ok && ts->rows.size() == dump.frame_count() + 1) {
      // v4l2-ctl stamped the frame it was writing when the capture was cut: not an error.
    } else if (partial_ok && ts->rows.size() > dump.frame_count()) {
      // Many more stamps than frames: not a capture cut off in its last frame but frames of
      // another size or format (--allow-partial must not turn that into a believable run).
      throw ConfigError(
          o.dump_path + ": " + std::to_string(dump.frame_count()) + " whole frames of " +
          std::to_string(sum.width) + "x" + std::to_string(sum.height) + " " +
          std::string(to_string(sum.format)) + " and " + std::to_string(dump.trailing_bytes()) +
          " bytes more, but " + ts_path + " has " + std::to_string(ts->rows.size()) +
          " timestamps: --allow-partial accepts a dump cut off in its last frame (" +
          std::to_string(dump.frame_count()) + " or " + std::to_string(dump.frame_count() + 1) +
          " timestamps); check --size and --pixel-format");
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

  // OUT.partial until the end: a reader (or a replay killed by SIGKILL) never finds a CSV cut
  // mid-row under the final name.
  AtomicOutputFile out(o.out_path);
  static char outbuf[1 << 16];
  std::setvbuf(out.file(), outbuf, _IOFBF, sizeof outbuf);
  PoseCsvWriter writer(out.file(), estimator->extra_column_names(), estimator->stage_names(),
                       o.timing_columns);
  writer.header();

  const auto stages = estimator->stage_names();
  // Fixed-size: a soak of millions of frames keeps the same footprint as a short replay.
  std::vector<LatencyHistogram> stage_hist(stages.size());
  LatencyHistogram total_hist;
  std::optional<TruthComparison> truth;
  {
    std::string path = o.truth_path.value_or(o.dump_path + ".truth.csv");
    if (!o.truth_path && !file_exists(path)) {
      path.clear();
    }
    if (!path.empty()) {
      TruthFile t = read_truth(path);
      sum.truth_path = path;
      sum.truth_error = t.error;
      truth.emplace(std::move(t));
    }
  }
  std::unique_ptr<DeckReplay> deck;
  if (depth_camera) {
    const auto* h = std::get_if<HMarkerTarget>(&target.target);
    deck = std::make_unique<DeckReplay>(
        *o.depth_path, *depth_camera, CameraMount::spec_default(),
        h != nullptr ? std::optional<HMarkerTarget>(*h) : std::nullopt,
        o.deck_out_path.empty() ? default_deck_out(o.out_path) : o.deck_out_path, fps);
    if (truth) {
      deck->set_truth(&truth->truth());
    }
  }
  // A faulty input stops after its good prefix, so only a clean one is looped.
  const std::uint64_t passes = limit_error ? 1 : std::max<std::uint64_t>(1, o.loops);
  // What one pass adds to frame numbers and times so that they keep increasing: the span of
  // the pass plus one frame interval (the mean one, from the .ts.csv or --fps).
  std::uint64_t frame_period = limit;
  std::int64_t time_period_ns = 0;
  if (ts && limit > 0) {
    const FrameStamp& first = ts->rows.front();
    const FrameStamp& last = ts->rows[limit - 1];
    frame_period = last.frame - first.frame + 1;
    const std::int64_t interval_ns =
        limit > 1 ? (last.t_ns - first.t_ns) / static_cast<std::int64_t>(last.frame - first.frame)
                  : std::llround(1e9 / fps);
    time_period_ns = last.t_ns - first.t_ns + interval_ns;
  }
  const std::uint64_t total_frames = limit * passes;
  std::vector<std::uint8_t> buffer(frame_bytes);
  const ImageView view = make_view(buffer, sum.format, sum.width, sum.height);
  bool stopped = false;
  for (std::uint64_t pass = 0; pass < passes && !stopped; ++pass) {
    if (pass > 0 && !dump.rewind()) {
      limit_to(0, *dump.error());
      break;
    }
    for (std::uint64_t i = 0; i < limit; ++i) {
      if (o.stop_requested && o.stop_requested()) {
        sum.interrupted = true;
        stopped = true;
        break;
      }
      if (!dump.next(buffer)) {
        limit_to(i, dump.error() ? *dump.error() : InputError{o.dump_path, 0, -1, "read failed"});
        stopped = true;
        break;
      }
      const std::uint64_t base_frame = ts ? ts->rows[i].frame : i;
      std::uint64_t frame_no = base_frame + pass * frame_period;
      std::int64_t t_ns = ts ? frame_time(i) + static_cast<std::int64_t>(pass) * time_period_ns
                             : std::llround(static_cast<double>(i + pass * limit) * (1e9 / fps));
      if (deck) {
        deck->run_until(t_ns);  // the depth frames before this one, with the poses before it
      }
      const VisionMeasurement m = estimator->process(view, frame_no, t_ns);
      writer.row(m);
      if (deck && m.ok()) {
        deck->marker_pose(m.target_from_body, t_ns, m.covariance);
      }
      ++sum.frames_processed;
      sum.frames_ok += m.ok() ? 1 : 0;
      sum.integrity.add(m.flags);
      // The truth describes one pass; later passes repeat it, so comparing once is enough.
      if (truth && m.ok() && pass == 0) {
        // The same Euler extraction as the CSV, so the figures describe the written numbers.
        const EulerZyx e = moire::det_euler_from_rotation(m.target_from_body.R);
        const double xyz[3] = {m.target_from_body.p.x(), m.target_from_body.p.y(),
                               m.target_from_body.p.z()};
        const double rpy[3] = {rad_to_deg(e.roll_rad), rad_to_deg(e.pitch_rad),
                               rad_to_deg(e.yaw_rad)};
        truth->add(base_frame, xyz, rpy);
      }
      std::int64_t tot = 0;
      for (std::size_t k = 0; k < stages.size(); ++k) {
        stage_hist[k].add(m.stage_ns[k]);
        tot += m.stage_ns[k];
      }
      total_hist.add(tot);
      if (o.progress) {
        o.progress(sum.frames_processed, total_frames);
      }
    }
    if (!stopped) {
      ++sum.loops_done;
    }
  }
  if (!writer.ok()) {
    throw std::runtime_error(o.out_path + ": write failed: " + std::strerror(errno));
  }
  if (const std::string err = out.commit(); !err.empty()) {
    throw std::runtime_error(err);
  }
  sum.output_written = true;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    sum.stages.push_back(stats_of(std::string(stages[k]), stage_hist[k]));
  }
  sum.stages.push_back(stats_of("total", total_hist));
  if (truth) {
    sum.truth = truth->figures();
  }
  if (deck) {
    sum.deck = deck->finish();
  }
  // A cut-off dump explains a timestamp count that does not match, so it is the one reported.
  if (limit_error && !(count_mismatch && dump.error())) {
    sum.error = limit_error;
  } else if (dump.error() && !(partial_ok && dump.only_partial_tail())) {
    sum.error = dump.error();  // the trailing partial frame (or a read error)
  }
  if (!sum.error && sum.deck && sum.deck->error) {
    sum.error = sum.deck->error;  // the depth stream stopped early: its rows before it stand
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
  if (s.loops_done > 1) {
    std::snprintf(line, sizeof line, "  looped the dump %llu times\n",
                  static_cast<unsigned long long>(s.loops_done));
    t += line;
  }
  if (s.ignored_tail_bytes > 0) {
    std::snprintf(line, sizeof line,
                  "  --allow-partial: ignored the last %llu bytes (a partial frame of %zu)\n",
                  static_cast<unsigned long long>(s.ignored_tail_bytes),
                  deckhand::frame_bytes(s.format, s.width, s.height));
    t += line;
  }
  const double rate = s.frames_processed ? 100.0 * s.frames_ok / s.frames_processed : 0.0;
  std::snprintf(line, sizeof line, "  pose measured in %llu frames (%.1f %%), lost %llu\n",
                static_cast<unsigned long long>(s.frames_ok), rate,
                static_cast<unsigned long long>(s.frames_processed - s.frames_ok));
  t += line;
  std::snprintf(
      line, sizeof line,
      "  integrity: cross-check resolved %llu, failed (lost) %llu; history dropped %llu\n",
      static_cast<unsigned long long>(s.integrity.cross_check_resolved),
      static_cast<unsigned long long>(s.integrity.cross_check_failed),
      static_cast<unsigned long long>(s.integrity.history_dropped));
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
  if (!s.truth_path.empty()) {
    if (s.truth_error) {
      t += "  truth: " + s.truth_error->text() + " (compared the rows before it)\n";
    }
    if (s.truth) {
      const auto& f = *s.truth;
      std::snprintf(line, sizeof line,
                    "  vs truth (%s): %llu frames compared, %llu without truth\n",
                    s.truth_path.c_str(), static_cast<unsigned long long>(f.compared),
                    static_cast<unsigned long long>(f.without_truth));
      t += line;
      std::snprintf(line, sizeof line,
                    "    position RMSE x %.2f  y %.2f  z %.2f mm   (max %.2f %.2f %.2f)\n",
                    f.rmse_xyz_m[0] * 1e3, f.rmse_xyz_m[1] * 1e3, f.rmse_xyz_m[2] * 1e3,
                    f.max_xyz_m[0] * 1e3, f.max_xyz_m[1] * 1e3, f.max_xyz_m[2] * 1e3);
      t += line;
      std::snprintf(line, sizeof line,
                    "    angle RMSE roll %.3f  pitch %.3f  yaw %.3f deg   (max %.3f %.3f %.3f)\n",
                    f.rmse_rpy_deg[0], f.rmse_rpy_deg[1], f.rmse_rpy_deg[2], f.max_rpy_deg[0],
                    f.max_rpy_deg[1], f.max_rpy_deg[2]);
      t += line;
    }
  }
  if (s.deck) {
    const DeckReplaySummary& d = *s.deck;
    const double pct = d.frames_processed ? 100.0 * d.planes_ok / d.frames_processed : 0.0;
    std::snprintf(line, sizeof line,
                  "  deck: %llu of %llu depth frames (%dx%d %s), plane in %llu (%.1f %%), region "
                  "from the marker in %llu\n",
                  static_cast<unsigned long long>(d.frames_processed),
                  static_cast<unsigned long long>(d.frames_in_dump), d.width, d.height,
                  d.format.c_str(), static_cast<unsigned long long>(d.planes_ok), pct,
                  static_cast<unsigned long long>(d.roi_from_marker));
    t += line;
    if (d.compared > 0) {
      std::snprintf(
          line, sizeof line,
          "    deck vs truth: %llu planes, RMSE height %.2f mm  roll %.3f  pitch %.3f deg\n",
          static_cast<unsigned long long>(d.compared), d.rmse_height_m * 1e3, d.rmse_roll_deg,
          d.rmse_pitch_deg);
      t += line;
    }
    t += "  wrote " + d.out_path + "\n";
  }
  t += "  wrote " + out_path + "\n";
  return t;
}

}  // namespace deckhand::replay
