#include <gtest/gtest.h>

#include <cmath>

#include "control/discrete.h"

namespace deckhand::control {
namespace {

// Step response of K(1+s/z)/(1+s/p): y(t) = K [1 + (p/z − 1) e^{−pt}].
TEST(LeadCompensator, TustinStepResponseMatchesContinuous) {
  const double K = 2.0, z = 1.5, p = 12.0, fs = 200.0;
  LeadCompensator lead(K, z, p, fs, -1e9, 1e9);
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double y = lead.step(1.0);
    // Tustin samples the response half a step later than the sample instant.
    const double t = (k + 0.5) / fs;
    const double expect = K * (1.0 + (p / z - 1.0) * std::exp(-p * t));
    worst = std::max(worst, std::fabs(y - expect) / (K * p / z));
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(lead.output(), K, 1e-9);  // DC gain
}

TEST(LeadCompensator, EqualZeroAndPoleIsAPureGain) {
  LeadCompensator lead(3.0, 5.0, 5.0, 100.0, -1e9, 1e9);
  EXPECT_NEAR(lead.step(0.7), 2.1, 1e-12);
  EXPECT_NEAR(lead.step(-0.2), -0.6, 1e-12);
}

TEST(LeadCompensator, OutputIsClampedAndResetIsBumpless) {
  LeadCompensator lead(1.0, 1.0, 10.0, 200.0, -0.5, 0.5);
  EXPECT_DOUBLE_EQ(lead.step(100.0), 0.5);
  lead.reset(0.2);
  EXPECT_DOUBLE_EQ(lead.output(), 0.2);
  EXPECT_NEAR(lead.step(0.2), 0.2, 1e-12);  // steady: no jump
}

TEST(Pid, ConditionalIntegrationPreventsWindup) {
  PidGains g;
  g.kp = 1.0;
  g.ki = 2.0;
  g.out_min = -1.0;
  g.out_max = 1.0;
  Pid pid(g, 100.0);
  for (int k = 0; k < 500; ++k) {
    EXPECT_LE(pid.step(5.0, 0.0), 1.0);  // saturated for 5 s
  }
  // Windup would leave ~50 in the integrator; conditional integration keeps it at what the
  // output could use.
  EXPECT_LE(pid.integral(), 1.0);
  EXPECT_TRUE(pid.saturated());
  // The error reverses: the output leaves saturation at once.
  EXPECT_LT(pid.step(-1.0, 0.0), 0.0);
}

TEST(Pid, TrapezoidalIntegral) {
  PidGains g;
  g.ki = 1.0;
  Pid pid(g, 10.0);
  pid.step(0.0, 0.0);
  const double u = pid.step(1.0, 0.0);  // ∫ over one step of a ramp 0 → 1: T/2
  EXPECT_DOUBLE_EQ(u, 0.05);
  EXPECT_DOUBLE_EQ(pid.step(1.0, 0.0), 0.15);
}

TEST(SlewLimiter, LimitsTheStep) {
  SlewLimiter s(2.0, 100.0);
  s.reset(0.0);
  EXPECT_DOUBLE_EQ(s.step(1.0), 0.02);
  EXPECT_DOUBLE_EQ(s.step(0.0), 0.0);
}

}  // namespace
}  // namespace deckhand::control
