#include "evaluate.h"

#include <cmath>

namespace deckhand::hmarker::test {

PoseError pose_error(const Pose& est, const Pose& truth) {
  auto err = [&](const Pose& t) {
    const EulerZyx a = euler_from_rotation(est.R), b = euler_from_rotation(t.R);
    PoseError e{};
    e.x_m = est.p.x() - t.p.x();
    e.y_m = est.p.y() - t.p.y();
    e.z_m = est.p.z() - t.p.z();
    e.roll_rad = wrap_pi(a.roll_rad - b.roll_rad);
    e.pitch_rad = wrap_pi(a.pitch_rad - b.pitch_rad);
    e.yaw_rad = wrap_pi(a.yaw_rad - b.yaw_rad);
    return e;
  };
  Pose twin = truth;
  const Mat3 Rz = Eigen::AngleAxisd(kPi, Vec3::UnitZ()).toRotationMatrix();
  twin.R = Rz * truth.R;
  twin.p = Rz * truth.p;
  PoseError a = err(truth), b = err(twin);
  b.twin = true;
  a.twin = false;
  return std::abs(a.yaw_rad) <= std::abs(b.yaw_rad) ? a : b;
}

void AccuracyStats::add(const VisionMeasurement& m, const Pose& truth) {
  ++frames;
  if (m.ok()) {
    ++detected;
    errors.push_back(pose_error(m.target_from_body, truth));
  }
}

double AccuracyStats::rmse(int c) const {
  if (errors.empty()) {
    return 0;
  }
  double s = 0;
  for (const PoseError& e : errors) {
    const double v[6] = {e.x_m, e.y_m, e.z_m, e.roll_rad, e.pitch_rad, e.yaw_rad};
    s += v[c] * v[c];
  }
  return std::sqrt(s / double(errors.size()));
}

}  // namespace deckhand::hmarker::test
