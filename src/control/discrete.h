#pragma once
// Discrete-time building blocks of the loops, designed in continuous time and discretised for
// the loop's fixed rate with Tustin's bilinear map s = (2/T)(1 − z⁻¹)/(1 + z⁻¹). Tustin keeps a
// stable design stable and maps the lead's phase bump to within a few per cent of its
// continuous frequency at these rates (crossovers ≤ 10 rad/s against π·200 rad/s Nyquist), so
// no pre-warping is applied. Value types; reentrant; one owner per instance.
#include <algorithm>
#include <cmath>

namespace deckhand::control {

// C(s) = K (1 + s/z) / (1 + s/p), p > z > 0 (phase lead); z = p gives a pure gain K.
class LeadCompensator {
 public:
  LeadCompensator() = default;
  LeadCompensator(double gain, double zero_rad_s, double pole_rad_s, double rate_hz, double out_min,
                  double out_max);
  double step(double u);
  // Bumpless start: as if the input had been u for ever (the output is K·u, clamped).
  void reset(double u);
  double output() const noexcept { return y_; }
  double b0() const noexcept { return b0_; }
  double b1() const noexcept { return b1_; }
  double a1() const noexcept { return a1_; }

 private:
  double b0_ = 0.0, b1_ = 0.0, a1_ = 0.0, gain_ = 0.0;
  double out_min_ = -INFINITY, out_max_ = INFINITY;
  double u_ = 0.0, y_ = 0.0;
};

struct PidGains {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
  double integral_limit = INFINITY;  // |ki·∫e| bound, in output units
  double out_min = -INFINITY;
  double out_max = INFINITY;
};

// u = kp·e + ki·∫e dt + kd·ė, with ė supplied by the caller (the estimator's velocity or rate:
// no numerical differentiation of a noisy measurement, no derivative kick on set-point steps).
// The integral is trapezoidal (Tustin); anti-windup by conditional integration: the integrator
// holds while the output is saturated and the error would drive it further into saturation.
class Pid {
 public:
  Pid() = default;
  Pid(const PidGains& gains, double rate_hz) : g_(gains), dt_(1.0 / rate_hz) {}
  double step(double error, double error_rate);
  void reset(double integral = 0.0) {
    integral_ = integral;
    e_prev_ = 0.0;
    have_prev_ = false;
  }
  double integral() const noexcept { return integral_; }
  bool saturated() const noexcept { return saturated_; }

 private:
  PidGains g_;
  double dt_ = 0.005;
  double integral_ = 0.0;  // ki·∫e, in output units
  double e_prev_ = 0.0;
  bool have_prev_ = false;
  bool saturated_ = false;
};

// First-order low-pass 1/(τs + 1), Tustin. τ = 0 passes the input through.
class LowPass {
 public:
  LowPass() = default;
  LowPass(double tau_s, double rate_hz) {
    const double c = 2.0 * rate_hz * tau_s;
    b_ = 1.0 / (1.0 + c);
    a_ = (1.0 - c) / (1.0 + c);
  }
  double step(double u) {
    y_ = b_ * (u + u_) - a_ * y_;
    u_ = u;
    return y_;
  }
  void reset(double y) { u_ = y_ = y; }
  double value() const noexcept { return y_; }

 private:
  double b_ = 0.5, a_ = 0.0, u_ = 0.0, y_ = 0.0;
};

// Limits how fast a value may change: at most rate_per_s · T per step.
class SlewLimiter {
 public:
  SlewLimiter() = default;
  SlewLimiter(double rate_per_s, double rate_hz) : max_step_(rate_per_s / rate_hz) {}
  double step(double target) {
    y_ += std::clamp(target - y_, -max_step_, max_step_);
    return y_;
  }
  void reset(double y) { y_ = y; }
  double value() const noexcept { return y_; }

 private:
  double max_step_ = INFINITY;
  double y_ = 0.0;
};

}  // namespace deckhand::control
