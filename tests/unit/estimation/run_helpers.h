#pragma once
// Drives a StateEstimator through a simulated event stream and measures its error.
#include <cmath>
#include <functional>
#include <vector>

#include "estimation/state_estimator.h"
#include "sim.h"

namespace deckhand::est::sim {

struct ErrorStats {
  Vec3 sum_sq = Vec3::Zero();
  std::size_t n = 0;
  void add(const Vec3& e) {
    sum_sq += e.cwiseProduct(e);
    ++n;
  }
  Vec3 rmse() const { return n ? Vec3((sum_sq / static_cast<double>(n)).cwiseSqrt()) : Vec3(); }
};

struct RunStats {
  ErrorStats fused;       // estimate at every IMU step vs truth at that step
  ErrorStats raw_vision;  // each vision pose vs truth at its capture time
  ErrorStats fused_yaw;   // (yaw error, 0, 0)
};

// Feeds every event; `on_imu(nav, truth)` after each IMU sample. Evaluation starts at
// `warmup_s` after the first sample.
inline RunStats run(StateEstimator& est, const std::vector<Event>& events, double warmup_s,
                    const std::function<void(const NavState&, const Truth&)>& on_imu = {}) {
  RunStats r;
  const std::int64_t t_eval = kStartNs + static_cast<std::int64_t>(warmup_s * 1e9);
  for (const Event& e : events) {
    switch (e.kind) {
      case Event::Kind::kImu:
        est.add_imu(e.imu);
        if (on_imu) {
          on_imu(est.nav(), e.truth);
        }
        if (e.truth.t_ns >= t_eval && est.nav().valid()) {
          r.fused.add(est.nav().p_TB - e.truth.p);
          r.fused_yaw.add(Vec3(wrap_pi(est.nav().attitude.yaw_rad - e.truth.e.yaw_rad), 0, 0));
        }
        break;
      case Event::Kind::kVision:
        est.add_vision(e.vision);
        if (e.truth.t_ns >= t_eval) {
          r.raw_vision.add(e.vision.target_from_body.p - e.truth.p);
        }
        break;
      case Event::Kind::kRange: est.add_range(e.range); break;
    }
  }
  return r;
}

}  // namespace deckhand::est::sim
