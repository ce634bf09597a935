#include "vision/nested/nested_estimator.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "vision/nested/nested_frames.h"

namespace deckhand::nested {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<std::string_view, 3> kNestedColumns{"marker", "runs", "nested_dpos_m"};

std::vector<Vec3> checked_points(const MarkerSpec& s, const char* which) {
  if (!s.estimator) {
    throw std::invalid_argument(std::string("nested estimator: no ") + which + " estimator");
  }
  return s.key_points_T;
}

}  // namespace

NestedEstimator::NestedEstimator(const CameraModel& camera, const CameraMount& mount,
                                 MarkerSpec outer, MarkerSpec inner, const NestedSettings& settings)
    : handover_(camera, mount, checked_points(outer, "outer"), checked_points(inner, "inner"),
                settings.handover),
      settings_(settings) {
  outer_.spec = std::move(outer);
  inner_.spec = std::move(inner);
  const auto a = outer_.spec.estimator->extra_column_names();
  const auto b = inner_.spec.estimator->extra_column_names();
  const auto sa = outer_.spec.estimator->stage_names();
  const auto sb = inner_.spec.estimator->stage_names();
  if (a.size() != b.size() || !std::equal(a.begin(), a.end(), b.begin()) ||
      sa.size() != sb.size() || !std::equal(sa.begin(), sa.end(), sb.begin())) {
    throw std::invalid_argument(
        "nested estimator: the outer and inner estimators must be of one family (the same "
        "CSV columns and stages)");
  }
  if (a.size() + kNestedColumns.size() > VisionMeasurement::kMaxExtra) {
    throw std::invalid_argument("nested estimator: too many extra columns");
  }
  family_columns_ = a.size();
  columns_.assign(a.begin(), a.end());
  columns_.insert(columns_.end(), kNestedColumns.begin(), kNestedColumns.end());
  name_ = "nested-" + std::string(outer_.spec.estimator->name());
}

std::span<const std::string_view> NestedEstimator::extra_column_names() const {
  return columns_;
}

std::span<const std::string_view> NestedEstimator::stage_names() const {
  return outer_.spec.estimator->stage_names();
}

void NestedEstimator::set_attitude_hint(const EulerZyx& imu_attitude, std::int64_t t_ns) {
  if (outer_.spec.estimator->wants_attitude_hint()) {
    outer_.spec.estimator->set_attitude_hint(imu_attitude, t_ns);
  }
  if (inner_.spec.estimator->wants_attitude_hint()) {
    inner_.spec.estimator->set_attitude_hint(imu_attitude, t_ns);
  }
}

bool NestedEstimator::wants_attitude_hint() const {
  return outer_.spec.estimator->wants_attitude_hint() ||
         inner_.spec.estimator->wants_attitude_hint();
}

void NestedEstimator::reset() {
  for (Marker* m : {&outer_, &inner_}) {
    m->spec.estimator->reset();
    m->has_run = false;
    m->has_failed = false;
  }
  have_last_ = false;
  current_ = Source::kOuter;
}

bool NestedEstimator::recent(std::int64_t t_ns, double max_age_s) const noexcept {
  if (!have_last_) {
    return false;
  }
  const std::int64_t dt = t_ns > last_t_ns_ ? t_ns - last_t_ns_ : last_t_ns_ - t_ns;
  return static_cast<double>(dt) <= max_age_s * 1e9;
}

bool NestedEstimator::avoided(Source s, std::int64_t t_ns) const noexcept {
  const Marker& m = s == Source::kOuter ? outer_ : inner_;
  return m.has_failed && t_ns >= m.failed_ns &&
         static_cast<double>(t_ns - m.failed_ns) < settings_.retry_after_failure_s * 1e9;
}

void NestedEstimator::failed(Source s, std::int64_t t_ns) noexcept {
  Marker& m = marker(s);
  m.has_failed = true;
  m.failed_ns = t_ns;
}

VisionMeasurement NestedEstimator::run(Source s, const ImageView& image, std::uint64_t frame,
                                       std::int64_t t_ns, const VisionMeasurement* ref) {
  Marker& mk = marker(s);
  if (mk.spec.stateless) {
    mk.spec.estimator->reset();
  } else if (mk.has_run) {
    const std::int64_t dt = t_ns > mk.last_run_ns ? t_ns - mk.last_run_ns : mk.last_run_ns - t_ns;
    if (static_cast<double>(dt) > settings_.history_max_gap_s * 1e9) {
      mk.spec.estimator->reset();
      ++stats_.resets;
    }
  }
  mk.has_run = true;
  mk.last_run_ns = t_ns;
  VisionMeasurement m = mk.spec.estimator->process(image, frame, t_ns);
  if (!m.ok()) {
    return m;
  }
  const Pose in_marker = m.target_from_body;
  const Mat6 cov_marker = m.covariance;
  map_to_target(mk.spec.target_from_marker, m.target_from_body, m.covariance);
  if (s == Source::kInner) {
    m.flags |= kFlagInnerMarker;
  }
  // A marker that looks the same after a half turn: its own estimator resolved the twin from
  // its own history; the nested chain (both markers' fixes: this frame's other marker, else the
  // last output) is the longer one. An anchored yaw (the IMU's heading) is kept as measured.
  const bool have_ref = ref != nullptr || recent(t_ns, settings_.prediction_max_age_s);
  const Mat3& ref_R = ref != nullptr ? ref->target_from_body.R : last_pose_.R;
  const bool ref_anchored =
      ref != nullptr ? (ref->flags & kFlagYawAmbiguous) == 0 : last_yaw_anchored_;
  if (mk.spec.half_turn_symmetric && (m.flags & kFlagYawAmbiguous) != 0 && have_ref &&
      heading_agreement(m.target_from_body.R, ref_R) < 0) {
    Pose p = in_marker;
    Mat6 c = cov_marker;
    half_turn(p, c);
    map_to_target(mk.spec.target_from_marker, p, c);
    m.target_from_body = p;
    m.covariance = c;
    m.flags |= kFlagYawFromContinuity;
    if (ref_anchored) {
      m.flags &= ~static_cast<std::uint32_t>(kFlagYawAmbiguous);
    }
    ++stats_.half_turns;
  }
  return m;
}

VisionMeasurement NestedEstimator::process(const ImageView& image, std::uint64_t frame,
                                           std::int64_t t_capture_ns) {
  ++stats_.frames;
  Source first = Source::kOuter;
  bool predicted = false;
  if (recent(t_capture_ns, settings_.prediction_max_age_s)) {
    last_visibility_ = handover_.visibility(last_pose_);
    first = handover_.preferred(last_visibility_, current_);
    predicted = first != current_;
  }
  auto other_of = [](Source s) { return s == Source::kOuter ? Source::kInner : Source::kOuter; };
  if (predicted && avoided(first, t_capture_ns)) {
    first = other_of(first);
    ++stats_.held_off;
  }
  const Source other = other_of(first);
  VisionMeasurement a = run(first, image, frame, t_capture_ns, nullptr);
  VisionMeasurement b;
  bool ran_b = false, use_b = false;
  double dpos = kNaN;
  if (a.ok()) {
    last_visibility_ = handover_.visibility(a.target_from_body);
    // The frame's own pose decides which marker it is read from; the history only chose the
    // order (and, inside the hysteresis band, keeps the current one).
    if (handover_.preferred(last_visibility_, first) != first) {
      if (avoided(other, t_capture_ns)) {
        ++stats_.held_off;
      } else {
        b = run(other, image, frame, t_capture_ns, &a);
        ran_b = true;
        if (b.ok()) {
          dpos = (b.target_from_body.p - a.target_from_body.p).norm();
          use_b = true;
        } else {
          failed(other, t_capture_ns);
        }
      }
    }
  } else {
    if (predicted) {
      failed(first, t_capture_ns);
    }
    b = run(other, image, frame, t_capture_ns, nullptr);
    ran_b = true;
    use_b = true;
  }
  if (ran_b) {
    ++stats_.second_runs;
  }
  VisionMeasurement& m = use_b ? b : a;
  const Source chosen = use_b ? other : first;
  if (ran_b) {
    for (std::size_t i = 0; i < m.stage_ns.size(); ++i) {
      m.stage_ns[i] = a.stage_ns[i] + b.stage_ns[i];
    }
  }
  m.extra[family_columns_ + 1] = ran_b ? 2 : 1;
  m.extra[family_columns_ + 2] = dpos;
  if (!m.ok()) {
    m.extra[family_columns_] = kNaN;
    ++stats_.lost;
    return m;
  }
  if (use_b) {
    last_visibility_ = handover_.visibility(m.target_from_body);
  }
  m.extra[family_columns_] = static_cast<double>(chosen);
  if (have_last_ && chosen != current_) {
    ++stats_.switches;
  }
  ++(chosen == Source::kOuter ? stats_.outer : stats_.inner);
  current_ = chosen;
  have_last_ = true;
  last_pose_ = m.target_from_body;
  last_t_ns_ = t_capture_ns;
  last_yaw_anchored_ = (m.flags & kFlagYawAmbiguous) == 0;
  return m;
}

}  // namespace deckhand::nested
