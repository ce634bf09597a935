#pragma once
// The 15-state error-state EKF (Solà, "Quaternion kinematics for the error-state Kalman
// filter", 2017) in the target frame T (z down, gravity +z): nominal state p, v, q_TB, gyro
// bias, accel bias; error state δp, δv, δθ (body frame, right perturbation), δb_g, δb_a.
//
// This class is the filter's mathematics only: given a state and one input it produces the next
// state. Time ordering, delayed measurements and re-propagation are DelayedFusion's job, and
// the choice between filters is StateEstimator's.
//
// Reentrant: const member functions on an immutable configuration; all state is in State.
// Nothing allocates.
#include <cstdint>

#include "estimation/det_math.h"
#include "estimation/ekf_config.h"
#include "estimation/nav_state.h"
#include "estimation/samples.h"

namespace deckhand::est {

class ErrorStateEkf {
 public:
  static constexpr int kN = 15;
  static constexpr int kP = 0, kV = 3, kTheta = 6, kBg = 9, kBa = 12;  // error-state blocks

  struct State {
    bool initialised = false;
    std::int64_t t_ns = 0;
    Vec3 p = Vec3::Zero();
    Vec3 v = Vec3::Zero();
    Quat q;  // R_TB
    Vec3 gyro_bias = Vec3::Zero();
    Vec3 accel_bias = Vec3::Zero();
    // The target's own vertical velocity in T (EkfConfig::target_velocity_tau_s; zero when
    // off): not a filter state (no covariance), the high-passed sum of what the measurements
    // corrected in v's z.
    double target_vz = 0.0;
    Mat<kN, kN> P = Mat<kN, kN>::Zero();
    // Low-passed specific force, for the initial tilt from gravity.
    Vec3 accel_lpf = Vec3::Zero();
    bool have_accel = false;
    double accel_window_s = 0.0;    // how much accelerometer history accel_lpf holds
    Vec3 last_gyro = Vec3::Zero();  // newest raw gyro, for the published body rate
    std::int64_t t_last_vision_ns = 0;
    std::int64_t t_last_deck_ns = -1;  // capture time of the last accepted deck plane
    FusionCounters counters;
  };

  explicit ErrorStateEkf(const EkfConfig& config);

  State initial(const ImuSample& first) const;
  // Propagates from prev.t_ns to cur.t_ns with the mean of the two samples.
  void propagate(State& s, const ImuSample& prev, const ImuSample& cur) const;
  // Fuses a pose captured at m.t_ns into a state whose time is s.t_ns ≥ m.t_ns (at most one
  // IMU period later; the offset is compensated with the velocity).
  void fuse_vision(State& s, const VisionSample& m) const;
  void fuse_range(State& s, const RangeSample& r) const;
  // Height above the deck and roll/pitch relative to it, one 3-dof gated update.
  void fuse_deck_plane(State& s, const DeckPlaneSample& m) const;
  NavState nav(const State& s) const;

  const EkfConfig& config() const noexcept { return config_; }

 private:
  template <int M>
  bool update(State& s, const Mat<M, kN>& h, const Vec<M>& innovation, const Vec<M>& variance,
              double gate, double& nis) const;
  void initialise(State& s, const VisionSample& m, bool keep_tilt_and_biases) const;
  double yaw_innovation(State& s, const VisionSample& m, const Mat3& R) const;

  EkfConfig config_;
  Vec3 gravity_T_;
  // Chi-square gates for 1, 2 and 3 degrees of freedom.
  double vision_gate_[4] = {};
  double range_gate_ = 0.0;
  double deck_gate_ = 0.0;
};

}  // namespace deckhand::est
