// Stage 7 of TeleopController::step(), the slave filter (control/src/teleop_controller_slave.hpp):
// no filter passes the integrated command through untouched; a moving average's output against
// its closed form; the output step limited against the previous output (velocity, tip speed).
#include <gtest/gtest.h>

#include <alloc_counter.hpp>
#include <cmath>
#include <cstring>

#include "teleop/control/robots.hpp"
#include "teleop_controller_slave.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 1e-3;

JointVector puma_nominal() {
  JointVector q;
  q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  return q;
}

struct Rig {
  SerialChain chain{robots::puma560_like()};
  JointLimits limits;
  TipSpeedLimiter no_tip_limit{0.0};
  Rig() {
    limits.position_min = chain.position_min();
    limits.position_max = chain.position_max();
    limits.velocity_max = JointVector::Constant(1.0);    // 1 mrad per step
    limits.max_increment = JointVector::Constant(5e-3);  // 5 mrad per step
  }
};

FilterConfig moving_average(int order) {
  FilterConfig c;
  c.type = FilterKind::kMovingAverage;
  c.order = order;
  return c;
}

TEST(StepSlaveFilter, NoFilterPassesTheCommandThroughUntouched) {
  const Rig rig;
  VectorFilter<kSlaveJoints> none{FilterConfig{}, 1000.0};
  const JointVector q_out = puma_nominal();
  JointVector q_int = q_out;
  q_int[1] += 0.3;  // far beyond any limit: stage 6 already limited q_int, this stage passes it
  const Vector3 tip = rig.chain.forward(q_out).translation();
  const detail::SlaveStage s =
      detail::filter_slave(none, rig.limits, rig.no_tip_limit, rig.chain, q_int, q_out, tip, kDt);
  EXPECT_EQ(std::memcmp(s.command.data(), q_int.data(), sizeof(double) * kSlaveJoints), 0);
  EXPECT_FALSE(s.limits.velocity || s.limits.increment || s.limits.position);
  EXPECT_FALSE(s.tip_speed_limited);
}

TEST(StepSlaveFilter, MovingAverageOutputIsTheWindowMean) {
  const Rig rig;
  VectorFilter<kSlaveJoints> ma{moving_average(4), 1000.0};
  const JointVector q0 = puma_nominal();
  ma.reset(q0);
  JointVector q_out = q0;
  // The integrated command ramps 0.5 mrad per step on joint 1: the mean of the last 4 samples of
  // a window that starts full of q0 lags the ramp; every output step is within 1 mrad.
  for (int k = 1; k <= 8; ++k) {
    JointVector q_int = q0;
    q_int[0] += 5e-4 * k;
    const Vector3 tip = rig.chain.forward(q_out).translation();
    const detail::SlaveStage s =
        detail::filter_slave(ma, rig.limits, rig.no_tip_limit, rig.chain, q_int, q_out, tip, kDt);
    double mean = 0.0;  // of 5e-4 * max(j, 0) for j = k-3 .. k
    for (int j = k - 3; j <= k; ++j) {
      mean += 5e-4 * std::max(j, 0) / 4.0;
    }
    EXPECT_NEAR(s.command[0] - q0[0], mean, 1e-15) << k;
    EXPECT_LT((s.command.tail<5>() - q0.tail<5>()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_FALSE(s.limits.velocity || s.limits.increment);
    q_out = s.command;
  }
}

TEST(StepSlaveFilter, OutputStepIsLimitedAgainstThePreviousOutput) {
  const Rig rig;
  VectorFilter<kSlaveJoints> ma{moving_average(2), 1000.0};
  const JointVector q0 = puma_nominal();
  ma.reset(q0);
  JointVector q_int = q0;
  q_int[2] += 0.01;  // the mean moves 5 mrad: five times the velocity bound of 1 mrad
  const Vector3 tip = rig.chain.forward(q0).translation();
  const detail::SlaveStage s =
      detail::filter_slave(ma, rig.limits, rig.no_tip_limit, rig.chain, q_int, q0, tip, kDt);
  EXPECT_TRUE(s.limits.velocity);
  EXPECT_NEAR(s.command[2] - q0[2], 1e-3, 1e-15);
  // With a tip speed limit of 0.1 m/s the tip moves at most 0.1 mm in the step.
  VectorFilter<kSlaveJoints> ma2{moving_average(2), 1000.0};
  ma2.reset(q0);
  const TipSpeedLimiter tip_limit{0.1};
  const detail::SlaveStage t =
      detail::filter_slave(ma2, rig.limits, tip_limit, rig.chain, q_int, q0, tip, kDt);
  EXPECT_TRUE(t.tip_speed_limited);
  const double moved = (rig.chain.forward(t.command).translation() - tip).norm();
  EXPECT_LE(moved, 0.1 * kDt);
  EXPECT_GT(moved, 0.099 * kDt);
}

TEST(StepSlaveFilter, NothingAllocates) {
  const Rig rig;
  VectorFilter<kSlaveJoints> ma{moving_average(15), 1000.0};
  const JointVector q0 = puma_nominal();
  ma.reset(q0);
  const TipSpeedLimiter tip_limit{0.25};
  JointVector q_out = q0;
  const teleop::test::AllocationScope scope;
  for (int k = 0; k < 500; ++k) {
    const JointVector q_int = q0 + JointVector::Constant(1e-3 * std::sin(0.01 * k));
    const Vector3 tip = rig.chain.forward(q_out).translation();
    q_out =
        detail::filter_slave(ma, rig.limits, tip_limit, rig.chain, q_int, q_out, tip, kDt).command;
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(q_out.allFinite());
}

}  // namespace
}  // namespace teleop::control
