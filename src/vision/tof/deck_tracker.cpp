#include "vision/tof/deck_tracker.h"

#include <cmath>

namespace deckhand::tof {

std::string_view to_string(RoiSource s) noexcept {
  switch (s) {
    case RoiSource::kMarker: return "marker";
    case RoiSource::kWindow: return "window";
  }
  return "?";
}

DeckTracker::DeckTracker(const DepthCamera& depth, const CameraMount& mount,
                         std::optional<HMarkerTarget> marker, const DeckTrackerSettings& settings)
    : depth_(depth),
      mount_(mount),
      marker_(std::move(marker)),
      settings_(settings),
      fitter_(depth, mount, settings.fit),
      counts_(depth.frame_bytes() / 2) {}

void DeckTracker::set_marker_pose(const Pose& target_from_body, std::int64_t t_ns) noexcept {
  marker_pose_ = target_from_body;
  paint_pose_ = target_from_body;
  marker_t_ns_ = t_ns;
  marker_sigma_ = settings_.default_marker_sigma;
}

void DeckTracker::set_marker_pose(const Pose& target_from_body, std::int64_t t_ns,
                                  const Eigen::Matrix<double, 6, 6>& covariance) noexcept {
  set_marker_pose(target_from_body, t_ns);
  marker_sigma_ = MarkerPoseSigma::from_covariance(covariance, settings_.default_marker_sigma);
}

DeckMeasurement DeckTracker::measure(std::span<const std::uint8_t> frame,
                                     std::int64_t t_ns) noexcept {
  DeckMeasurement m;
  m.t_ns = t_ns;
  if (frame.size() != depth_.frame_bytes()) {
    m.plane.status = DeckPlaneStatus::kBadFrame;
    return m;
  }
  // Little-endian on the wire whatever the host is.
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    counts_[i] = static_cast<std::uint16_t>(frame[2 * i] | (frame[2 * i + 1] << 8));
  }
  const int w = depth_.model.width(), h = depth_.model.height();
  DepthRoi roi = DepthRoi::window(w, h, settings_.window_fraction);
  const bool fresh = marker_pose_ && t_ns - marker_t_ns_ <= settings_.marker_max_age_ns &&
                     t_ns - marker_t_ns_ >= -settings_.marker_max_age_ns;
  if (fresh && marker_) {
    if (const auto r = roi_from_marker(depth_, mount_, *marker_pose_, *marker_, 1.0,
                                       settings_.roi_margin_px)) {
      roi = *r;
      m.roi = RoiSource::kMarker;
    }
  }
  const Pose* paint_from =
      m.roi == RoiSource::kMarker ? &*marker_pose_ : (paint_pose_ ? &*paint_pose_ : nullptr);
  std::optional<PaintMask> paint;
  if (paint_from != nullptr && marker_) {
    // The fresh marker pose is widened by its age; the window's predicted pose (re-aimed by
    // every plane) only by the marker's σ: its drift in x, y and yaw is the robust weights' to
    // catch, a margin growing with the time since the H was lost would mask the whole view.
    const double age_s = m.roi == RoiSource::kMarker
                             ? std::abs(static_cast<double>(t_ns - marker_t_ns_)) * 1e-9
                             : 0.0;
    m.paint_margin_m = paint_margin_m(depth_, mount_, *paint_from, *marker_, marker_sigma_, age_s,
                                      settings_.paint);
    paint = paint_mask(depth_, mount_, *paint_from, *marker_, m.paint_margin_m);
    m.paint_masked = true;
  }
  m.plane = fitter_.fit(counts_, roi, paint ? &*paint : nullptr);
  if (m.plane.ok() && m.roi == RoiSource::kWindow && paint_pose_) {
    // The deck seen from where the vehicle is now: the plane's height and tilt, the marker's
    // last x, y and yaw (the plane says nothing about them).
    const double yaw = euler_from_rotation(paint_pose_->R).yaw_rad;
    paint_pose_->R = rotation_from_euler({m.plane.roll_rad, m.plane.pitch_rad, yaw});
    paint_pose_->p.z() = -m.plane.height_m;
  }
  return m;
}

}  // namespace deckhand::tof
