#pragma once
// Lin et al.'s baseline (UNSW, 2017): "an EKF with 12 degrees of freedom ... for each axis, the
// position, velocity, acceleration and sensor bias". Three independent 4-state Kalman filters
// on x, y, z of the target frame; the accelerometer, rotated into T by an attitude from a
// complementary filter (gyro integration, roll/pitch pulled toward gravity, yaw toward vision),
// measures acceleration + bias; vision and range measure position. Kept as the comparison point
// for the error-state EKF (docs/accuracy.md); selected with ekf.filter = "per_axis".
//
// Reentrant (const members; all state in State); no allocation.
#include <cstdint>

#include "estimation/det_math.h"
#include "estimation/ekf_config.h"
#include "estimation/nav_state.h"
#include "estimation/samples.h"

namespace deckhand::est {

class PerAxisFilter {
 public:
  struct State {  // NOLINT(bugprone-reserved-identifier): clang names the implicit array copy loop
                  // __i0
    bool initialised = false;
    std::int64_t t_ns = 0;
    Vec<4> x[3];     // per axis: position, velocity, acceleration, accelerometer bias
    Mat<4, 4> P[3];  // per axis
    Quat q;          // complementary-filter attitude R_TB
    Vec3 gyro_bias = Vec3::Zero();  // complementary filter's integral term (Mahony)
    Vec3 accel_lpf = Vec3::Zero();
    bool have_accel = false;
    double accel_window_s = 0.0;  // how much accelerometer history accel_lpf holds
    Vec3 last_gyro = Vec3::Zero();
    std::int64_t t_last_vision_ns = 0;
    std::int64_t t_last_deck_ns = -1;  // capture time of the last accepted deck plane
    FusionCounters counters;
  };

  explicit PerAxisFilter(const EkfConfig& config);

  State initial(const ImuSample& first) const;
  void propagate(State& s, const ImuSample& prev, const ImuSample& cur) const;
  void fuse_vision(State& s, const VisionSample& m) const;
  void fuse_range(State& s, const RangeSample& r) const;
  void fuse_deck_plane(State& s, const DeckPlaneSample& m) const;
  NavState nav(const State& s) const;

 private:
  void initialise(State& s, const VisionSample& m, bool keep) const;
  // A gated position update of the z axis at time t_ns (velocity-compensated); false if gated.
  bool update_z(State& s, double z_m, double sigma_m, std::int64_t t_ns, double gate,
                double& nis) const;

  EkfConfig config_;
  double vision_gate_ = 0.0;  // 3 dof
  double yaw_gate_ = 0.0;     // 1 dof
  double range_gate_ = 0.0;   // 1 dof
  double deck_gate_ = 0.0;    // 1 dof (height)
};

}  // namespace deckhand::est
