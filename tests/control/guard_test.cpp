// The Cartesian guard's pure parts against closed forms: the windowed master speed monitor and the
// commanded tip speed limiter (and its use in TeleopController::step()).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "teleop/control/master_speed_monitor.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/control/tip_speed_limiter.hpp"

namespace teleop::control {
namespace {

constexpr std::int64_t kMs = 1'000'000;  // [ns]

TEST(MasterSpeedMonitor, ConstantVelocityIsMeasuredExactlyOnceTheWindowIsCovered) {
  MasterSpeedMonitor m(10 * kMs, 1.0);
  const Vector3 v(0.3, -0.4, 0.0);  // 0.5 m/s
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(m.update(k * kMs, v * (k * 1e-3)), 0.0) << "judged before one window, k = " << k;
  }
  for (int k = 10; k < 40; ++k) {
    EXPECT_NEAR(m.update(k * kMs, v * (k * 1e-3)), 0.5, 1e-12);
    EXPECT_EQ(m.span_ns(), 10 * kMs);
    EXPECT_FALSE(m.over_limit());
  }
}

// The ramp: still, then 9 mm per 1 ms sample (9 m/s, under a 10 mm jump threshold).
// Over a 15 ms window the speed k samples into the ramp is 9 mm * k / 15 ms = 0.6 k m/s: above
// 1 m/s from the second ramp sample on.
TEST(MasterSpeedMonitor, RampUnderTheJumpThresholdIsOverTheLimitOnItsSecondSample) {
  MasterSpeedMonitor m(15 * kMs, 1.0);
  int k = 0;
  for (; k < 50; ++k) {
    m.update(k * kMs, Vector3::Zero());
  }
  EXPECT_EQ(m.speed_m_s(), 0.0);
  const int ramp_start = k - 1;
  m.update(k * kMs, Vector3(0.009, 0.0, 0.0));
  EXPECT_NEAR(m.speed_m_s(), 0.6, 1e-12);
  EXPECT_FALSE(m.over_limit());
  ++k;
  m.update(k * kMs, Vector3(0.018, 0.0, 0.0));
  EXPECT_NEAR(m.speed_m_s(), 1.2, 1e-12);
  EXPECT_TRUE(m.over_limit());
  EXPECT_EQ(k - ramp_start, 2);
}

TEST(MasterSpeedMonitor, AGapIsJudgedOverTheTimeItReallySpans) {
  MasterSpeedMonitor m(10 * kMs, 1.0);
  for (int k = 0; k <= 20; ++k) {
    m.update(k * kMs, Vector3::Zero());
  }
  // 30 ms without samples, then 6 mm further: 6 mm / 30 ms = 0.2 m/s (the base is the last sample
  // at least one window old, 20 ms).
  m.update(50 * kMs, Vector3(0.0, 0.006, 0.0));
  EXPECT_NEAR(m.speed_m_s(), 0.2, 1e-12);
  EXPECT_EQ(m.span_ns(), 30 * kMs);
}

TEST(MasterSpeedMonitor, OldOrNonFiniteSamplesAreNotUsed) {
  MasterSpeedMonitor m(5 * kMs, 1.0);
  for (int k = 0; k <= 5; ++k) {
    m.update(k * kMs, Vector3(0.001 * k, 0.0, 0.0));  // 1 m/s
  }
  EXPECT_NEAR(m.speed_m_s(), 1.0, 1e-12);
  // A repeated or earlier time stamp changes nothing.
  EXPECT_NEAR(m.update(5 * kMs, Vector3(5.0, 0.0, 0.0)), 1.0, 1e-12);
  EXPECT_NEAR(m.update(3 * kMs, Vector3(5.0, 0.0, 0.0)), 1.0, 1e-12);
  // NaN clears the history: not judged until a new window is covered.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(m.update(6 * kMs, Vector3(nan, 0.0, 0.0)), 0.0);
  for (int k = 7; k < 12; ++k) {
    EXPECT_EQ(m.update(k * kMs, Vector3(0.002 * k, 0.0, 0.0)), 0.0);
  }
  EXPECT_NEAR(m.update(12 * kMs, Vector3(0.024, 0.0, 0.0)), 2.0, 1e-12);
  EXPECT_TRUE(m.over_limit());
}

TEST(MasterSpeedMonitor, MoreSamplesThanItKeepsAreJudgedOverTheLastOnes) {
  MasterSpeedMonitor m(10 * kMs, 1.0);
  constexpr std::int64_t kStep = 10'000;  // 100 kHz: 1000 samples per window, 256 kept
  for (int k = 0; k < 2000; ++k) {
    m.update(k * kStep, Vector3(0.0, 0.0, -2.0 * 1e-5 * k));  // 2 m/s
  }
  EXPECT_NEAR(m.speed_m_s(), 2.0, 1e-9);
  EXPECT_EQ(m.span_ns(), static_cast<std::int64_t>(MasterSpeedMonitor::kCapacity - 1) * kStep);
  EXPECT_TRUE(m.over_limit());
}

TEST(MasterSpeedMonitor, RejectsABadWindowOrLimit) {
  EXPECT_THROW(MasterSpeedMonitor(0, 1.0), ParameterError);
  EXPECT_THROW(MasterSpeedMonitor(kMs, 0.0), ParameterError);
  EXPECT_THROW(MasterSpeedMonitor(kMs, std::numeric_limits<double>::infinity()), ParameterError);
}

// puncture_arm: joint 6 is prismatic along the tool axis, so moving only it moves the tip by
// exactly |dq6|: the limited increment is v_max * dt.
TEST(TipSpeedLimiter, PrismaticInsertionIsScaledToExactlyTheBound) {
  const SerialChain chain(robots::puncture_arm());
  const JointVector q = 0.5 * (chain.position_min() + chain.position_max());
  const Vector3 tip = chain.forward(q).translation();
  const TipSpeedLimiter limiter(0.25);  // 0.25 mm per 1 ms cycle
  JointVector dq = JointVector::Zero();
  dq[5] = 0.002;  // 2 mm in one cycle = 2 m/s
  EXPECT_TRUE(limiter.limit(chain, tip, q, 1e-3, dq));
  EXPECT_NEAR(dq[5], 0.00025, 1e-12);
  EXPECT_NEAR((chain.forward(q + dq).translation() - tip).norm(), 0.00025, 1e-12);
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(dq[j], 0.0);
  }
  // Under the bound: unchanged.
  JointVector small = JointVector::Zero();
  small[5] = 0.0002;
  EXPECT_FALSE(limiter.limit(chain, tip, q, 1e-3, small));
  EXPECT_EQ(small[5], 0.0002);
}

// A rotation of joint 1 (vertical axis) moves the tip along a chord 2 r sin(theta/2), r the tip's
// distance from the axis: the limited angle is 2 asin(v dt / 2r), the direction kept.
TEST(TipSpeedLimiter, RevoluteStepMatchesTheChordFormula) {
  const SerialChain chain(robots::puma560_like());
  JointVector q;
  q << 0.0, -0.7, -0.2, 0.0, 1.2, 0.0;
  const Vector3 tip = chain.forward(q).translation();
  const double r = std::hypot(tip.x(), tip.y());  // joint 1 axis = base z through the origin
  const double bound = 0.5 * 2e-3;                // 0.5 m/s over a 2 ms cycle
  JointVector dq = JointVector::Zero();
  dq[0] = 0.05;  // 0.05 rad in one cycle
  ASSERT_GT(2.0 * r * std::sin(0.025), bound);
  const TipSpeedLimiter limiter(0.5);
  EXPECT_TRUE(limiter.limit(chain, tip, q, 2e-3, dq));
  EXPECT_NEAR(dq[0], 2.0 * std::asin(bound / (2.0 * r)), 1e-9);
  EXPECT_LE((chain.forward(q + dq).translation() - tip).norm(), bound);
  EXPECT_GE((chain.forward(q + dq).translation() - tip).norm(), bound * (1.0 - 1e-6));
}

TEST(TipSpeedLimiter, ZeroIsNoLimitAndNegativeIsRejected) {
  const SerialChain chain(robots::puma560_like());
  const JointVector q = JointVector::Zero();
  JointVector dq = JointVector::Constant(0.01);
  const JointVector before = dq;
  EXPECT_FALSE(TipSpeedLimiter(0.0).limit(chain, chain.forward(q).translation(), q, 1e-3, dq));
  EXPECT_EQ(dq, before);
  EXPECT_THROW(TipSpeedLimiter(-1.0), ParameterError);
}

// In the controller: a master step that asks for ~5 mm in one cycle gives a commanded tip step of
// at most v_max * dt, flagged, and the tip keeps converging at that speed.
TEST(TipSpeedLimiter, ControllerClampsTheCommandedTipSpeed) {
  TeleopControllerConfig cfg;
  cfg.filters.master.type = FilterKind::kNone;
  cfg.mapping.lock_orientation = true;
  cfg.safety.max_tip_speed_m_s = 0.2;  // 0.2 mm per cycle
  TeleopController c(robots::puma560_like(), cfg);
  JointVector q;
  q << 0.0, -0.7, -0.2, 0.0, 1.2, 0.0;
  c.reset(q);
  StepInput in;
  in.engaged = true;
  in.measured_joints = q;
  StepOutput out = c.step(in);  // anchors
  Vector3 prev = out.commanded_pose.position;
  in.master_position = Vector3(0.005, 0.0, 0.0);
  int limited = 0;
  double max_step = 0.0;
  for (int k = 0; k < 60; ++k) {
    out = c.step(in);
    const double step = (out.commanded_pose.position - prev).norm();
    max_step = std::max(max_step, step);
    limited += out.flags.tip_speed_limited ? 1 : 0;
    prev = out.commanded_pose.position;
  }
  EXPECT_LE(max_step, 0.2e-3 * (1.0 + 1e-9));
  EXPECT_GE(limited, 20);  // 5 mm at 0.2 mm per cycle: at least 20 limited cycles
  EXPECT_LT(out.error_slave.head<3>().norm(), 1e-4);  // and it got there
}

}  // namespace
}  // namespace teleop::control
