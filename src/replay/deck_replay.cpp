#include "replay/deck_replay.h"

#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "replay/pose_csv.h"

namespace deckhand::replay {

namespace {

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

DeckReplay::DeckReplay(const std::string& depth_path, const DepthCamera& camera,
                       const CameraMount& mount, std::optional<HMarkerTarget> marker,
                       const std::string& out_path, double fps)
    : dump_(depth_path, camera.frame_bytes()),
      fps_(fps),
      tracker_(camera, mount, std::move(marker)) {
  const DepthCamera& cam = tracker_.camera();
  sum_.depth_path = depth_path;
  sum_.out_path = out_path;
  sum_.width = cam.model.width();
  sum_.height = cam.model.height();
  sum_.format = std::string(to_string(cam.pixel_format()));
  sum_.frames_in_dump = dump_.frame_count();
  limit_ = dump_.frame_count();
  if (dump_.error() && !dump_.only_partial_tail()) {
    sum_.error = dump_.error();  // nothing readable
  }
  const std::string ts_path = depth_path + ".ts.csv";
  if (exists(ts_path)) {
    ts_ = read_timestamps(ts_path);
    sum_.timestamps_from_file = true;
    if (ts_->error && ts_->rows.size() < limit_) {
      limit_ = ts_->rows.size();
      sum_.error = ts_->error;
    } else if (ts_->rows.size() < limit_) {
      limit_ = ts_->rows.size();
      sum_.error = InputError{ts_path, 0, -1,
                              std::to_string(ts_->rows.size()) + " timestamps for " +
                                  std::to_string(dump_.frame_count()) + " frames in " + depth_path};
    }
  }
  buffer_.resize(cam.frame_bytes());
  // DECK.csv.partial until finish(): a replay cut short leaves no half-written CSV.
  out_file_ = std::make_unique<AtomicOutputFile>(out_path);
  out_ = out_file_->file();
  const char* header =
      "frame,t_ns,status,roi,range_m,height_m,roll_deg,pitch_deg,sigma_height_m,sigma_roll_deg,"
      "sigma_pitch_deg,valid_points,inliers,rms_m\n";
  write_ok_ = std::fputs(header, out_) >= 0;
}

DeckReplay::~DeckReplay() = default;

std::int64_t DeckReplay::frame_time(std::uint64_t i) const {
  if (ts_) {
    return ts_->rows[i].t_ns;
  }
  return std::llround(static_cast<double>(i) * (1e9 / fps_));
}

void DeckReplay::marker_pose(const Pose& target_from_body, std::int64_t t_ns,
                             const Eigen::Matrix<double, 6, 6>& covariance) {
  tracker_.set_marker_pose(target_from_body, t_ns, covariance);
}

void DeckReplay::run_until(std::int64_t t_ns) {
  while (next_ < limit_ && frame_time(next_) < t_ns) {
    process(next_);
    ++next_;
  }
}

void DeckReplay::process(std::uint64_t i) {
  if (!dump_.next(buffer_)) {
    if (dump_.error()) {
      sum_.error = dump_.error();
    }
    limit_ = i;
    return;
  }
  const std::uint64_t frame = ts_ ? ts_->rows[i].frame : i;
  const std::int64_t t_ns = frame_time(i);
  const tof::DeckMeasurement m = tracker_.measure(buffer_, t_ns);
  ++sum_.frames_processed;
  sum_.roi_from_marker += m.roi == tof::RoiSource::kMarker ? 1 : 0;
  line_ = std::to_string(frame) + "," + std::to_string(t_ns) + ",";
  line_ += to_string(m.plane.status);
  line_ += ",";
  line_ += to_string(m.roi);
  const tof::DeckPlane& p = m.plane;
  if (p.ok()) {
    ++sum_.planes_ok;
    const double values[] = {p.range_along_axis_m,
                             p.height_m,
                             rad_to_deg(p.roll_rad),
                             rad_to_deg(p.pitch_rad),
                             std::sqrt(p.covariance(0, 0)),
                             rad_to_deg(std::sqrt(p.covariance(1, 1))),
                             rad_to_deg(std::sqrt(p.covariance(2, 2)))};
    for (std::size_t k = 0; k < std::size(values); ++k) {
      line_ += ",";
      append_fixed(&line_, values[k], k == 0 || k == 1 || k == 4 ? 6 : 5);
    }
    line_ += "," + std::to_string(p.valid_points) + "," + std::to_string(p.inliers) + ",";
    append_fixed(&line_, p.rms_m, 6);
    compare(frame, p);
  } else {
    line_ += ",,,,,,,,";
    line_ += std::to_string(p.valid_points);
    line_ += ",,";
  }
  line_ += "\n";
  write_ok_ = write_ok_ && std::fwrite(line_.data(), 1, line_.size(), out_) == line_.size();
}

void DeckReplay::compare(std::uint64_t frame, const tof::DeckPlane& p) {
  if (truth_ == nullptr) {
    return;
  }
  const auto& rows = truth_->rows;
  while (truth_cursor_ < rows.size() && rows[truth_cursor_].frame < frame) {
    ++truth_cursor_;
  }
  if (truth_cursor_ == rows.size() || rows[truth_cursor_].frame != frame) {
    return;
  }
  const TruthRow& t = rows[truth_cursor_];
  const double e[3] = {p.height_m + t.xyz_m[2], rad_to_deg(p.roll_rad) - t.rpy_deg[0],
                       rad_to_deg(p.pitch_rad) - t.rpy_deg[1]};
  for (int k = 0; k < 3; ++k) {
    sq_[k] += e[k] * e[k];
  }
  ++sum_.compared;
}

DeckReplaySummary DeckReplay::finish() {
  run_until(INT64_MAX);
  if (!write_ok_) {
    throw std::runtime_error(sum_.out_path + ": write failed: " + std::strerror(errno));
  }
  if (const std::string err = out_file_->commit(); !err.empty()) {
    throw std::runtime_error(err);
  }
  if (!sum_.error && dump_.error() && next_ == dump_.frame_count()) {
    sum_.error = dump_.error();  // the trailing partial frame, after every whole one
  }
  if (sum_.compared > 0) {
    const double n = static_cast<double>(sum_.compared);
    sum_.rmse_height_m = std::sqrt(sq_[0] / n);
    sum_.rmse_roll_deg = std::sqrt(sq_[1] / n);
    sum_.rmse_pitch_deg = std::sqrt(sq_[2] / n);
  }
  return sum_;
}

}  // namespace deckhand::replay
