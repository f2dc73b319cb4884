// Stage 6 of TeleopController::step(), the inverse kinematics with limits (control/src/
// teleop_controller_ik.hpp): the workspace box clip against closed forms, the mapping of a task's
// limiting joint to the limit flags, and the increment against forward kinematics (finite
// differences: the tip and the tool move by the demand to second order), within the joint limits,
// tip first and weighted.
#include <gtest/gtest.h>

#include <alloc_counter.hpp>
#include <cmath>

#include "so3.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop_controller_ik.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 1e-3;

JointVector puma_nominal() {
  JointVector q;
  q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  return q;
}

JointLimits limits_of(const SerialChain& chain) {
  JointLimits l;
  l.position_min = chain.position_min();
  l.position_max = chain.position_max();
  l.velocity_max = chain.velocity_max();
  l.max_increment = JointVector::Constant(0.005);
  return l;
}

struct Rig {
  SerialChain chain{robots::puma560_like()};
  PriorityIk priority{PriorityIkConfig{0.05, 0.02}};
  DampedLeastSquares dls{0.05, 5e-3};
  JointLimits limits{limits_of(chain)};
  [[nodiscard]] detail::IkSolvers solvers(IkPriority mode) const {
    return {priority, dls, limits, mode, 5e-3, 0.05, 1.0};
  }
};

TEST(StepIk, WorkspaceBoxStopsOutwardMotionOnTheFaceOnly) {
  const Vector3 lo(-1.0, -1.0, 0.0);
  const Vector3 hi(1.0, 1.0, 1.6);
  Vector3 dp(0.3, -0.2, 0.1);
  EXPECT_TRUE(detail::clip_to_box(Vector3(0.9, 0.0, 0.5), lo, hi, dp));
  EXPECT_NEAR(dp.x(), 0.1, 1e-15);  // up to the face x = 1
  EXPECT_EQ(dp.y(), -0.2);          // inside: untouched
  EXPECT_EQ(dp.z(), 0.1);
  dp = Vector3(-0.3, 0.0, -0.7);
  EXPECT_TRUE(detail::clip_to_box(Vector3(0.0, 0.0, 0.5), lo, hi, dp));
  EXPECT_EQ(dp.z(), -0.5);  // down to z = 0
  // Already outside (x = 1.2): no further out, back in freely.
  dp = Vector3(0.1, 0.0, 0.0);
  EXPECT_TRUE(detail::clip_to_box(Vector3(1.2, 0.0, 0.5), lo, hi, dp));
  EXPECT_EQ(dp.x(), 0.0);
  dp = Vector3(-0.1, 0.0, 0.0);
  EXPECT_FALSE(detail::clip_to_box(Vector3(1.2, 0.0, 0.5), lo, hi, dp));
  EXPECT_EQ(dp.x(), -0.1);
}

TEST(StepIk, TaskLimitIsThePositionIncrementOrVelocityLimitOfItsJoint) {
  JointLimits l;
  l.velocity_max = JointVector::Constant(1.0);    // 1 mrad per 1 ms step
  l.max_increment = JointVector::Constant(5e-3);  // 5 mrad per step
  TaskOutcome t;
  LimitFlags f;
  detail::add_task_limit(t, l, kDt, f);  // not limited: nothing
  EXPECT_FALSE(f.velocity || f.increment || f.position);
  t.limited = true;
  detail::add_task_limit(t, l, kDt, f);  // limited but no joint named: nothing
  EXPECT_FALSE(f.velocity || f.increment || f.position);
  t.limit_joint = 2;
  detail::add_task_limit(t, l, kDt, f);  // 1 mrad < 5 mrad: the velocity limit bound it
  EXPECT_TRUE(f.velocity);
  EXPECT_FALSE(f.increment || f.position);
  f = LimitFlags{};
  detail::add_task_limit(t, l, 10 * kDt, f);  // 10 mrad > 5 mrad: the increment limit did
  EXPECT_TRUE(f.increment);
  EXPECT_FALSE(f.velocity || f.position);
  f = LimitFlags{};
  t.limit_position = true;
  detail::add_task_limit(t, l, kDt, f);
  EXPECT_TRUE(f.position);
  EXPECT_FALSE(f.velocity || f.increment);
}

TEST(StepIk, IncrementMovesTheToolByTheDemandToSecondOrder) {
  const Rig rig;
  const JointVector q = puma_nominal();
  Isometry3 x0;
  Matrix6 jac;
  rig.chain.forward_and_jacobian(q, x0, jac);
  for (const IkPriority mode : {IkPriority::kTipFirst, IkPriority::kWeighted}) {
    for (const double scale : {1e-6, 1e-5, 1e-4}) {  // [m] and [rad] per step
      Vector6 dx;
      dx << 0.3 * scale, -0.5 * scale, 0.8 * scale, 0.2 * scale, 0.1 * scale, -0.4 * scale;
      const detail::IkStage s = detail::solve_increment(rig.solvers(mode), jac, dx, q, kDt);
      const Isometry3 x1 = rig.chain.forward(q + s.dq);
      const Vector3 dp = x1.translation() - x0.translation();
      const Vector3 dphi = detail::log_so3(x1.linear() * x0.linear().transpose());
      // Exact to first order (both solvers undamped this far from a singularity): what is left
      // is second order in the step, |dq|^2 times the arm's length scale (~1 m).
      const double tolerance = 10.0 * s.dq.squaredNorm() + 1e-15;
      EXPECT_LT((dp - dx.head<3>()).norm(), tolerance) << scale;
      EXPECT_LT((dphi - dx.tail<3>()).norm(), tolerance) << scale;
      EXPECT_FALSE(s.limits.velocity || s.limits.increment || s.limits.position);
      EXPECT_NEAR(s.manipulability, std::abs(jac.determinant()), 1e-12);
      EXPECT_FALSE(s.near_singular);
    }
  }
}

TEST(StepIk, LargeDemandStaysWithinTheJointStepBoundsAndSaysWhich) {
  const Rig rig;
  const JointVector q = puma_nominal();
  Isometry3 x0;
  Matrix6 jac;
  rig.chain.forward_and_jacobian(q, x0, jac);
  Vector6 dx;
  dx << 0.02, 0.0, 0.0, 0.0, 0.0, 0.0;  // 20 mm in one 1 ms step: 20 m/s
  for (const IkPriority mode : {IkPriority::kTipFirst, IkPriority::kWeighted}) {
    const detail::IkStage s = detail::solve_increment(rig.solvers(mode), jac, dx, q, kDt);
    for (int i = 0; i < kSlaveJoints; ++i) {
      const double bound = std::min(rig.limits.velocity_max[i] * kDt, rig.limits.max_increment[i]);
      EXPECT_LE(std::abs(s.dq[i]), bound + 1e-15) << i;
    }
    EXPECT_TRUE(s.limits.velocity || s.limits.increment);
    EXPECT_GT(s.dq.norm(), 0.0);
    if (mode == IkPriority::kTipFirst) {
      EXPECT_TRUE(s.tip.limited);
      EXPECT_GE(s.tip.limit_joint, 0);
    }
  }
}

TEST(StepIk, WristSingularityIsReported) {
  const Rig rig;
  JointVector q = puma_nominal();
  q[4] = 0.0;  // wrist axes 4 and 6 aligned
  Isometry3 x0;
  Matrix6 jac;
  rig.chain.forward_and_jacobian(q, x0, jac);
  Vector6 dx;
  dx << 1e-5, 0.0, 0.0, 0.0, 1e-4, 0.0;
  for (const IkPriority mode : {IkPriority::kTipFirst, IkPriority::kWeighted}) {
    const detail::IkStage s = detail::solve_increment(rig.solvers(mode), jac, dx, q, kDt);
    EXPECT_TRUE(s.near_singular);
    EXPECT_LT(s.manipulability, 1e-12);
    EXPECT_GT(s.damping, 0.0);
    EXPECT_TRUE(s.dq.allFinite());
  }
}

TEST(StepIk, NothingAllocates) {
  const Rig rig;
  const JointVector q = puma_nominal();
  Isometry3 x0;
  Matrix6 jac;
  rig.chain.forward_and_jacobian(q, x0, jac);
  Vector6 dx;
  dx << 1e-3, 2e-3, 0.0, 0.0, 1e-3, 0.0;
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 200; ++i) {
    for (const IkPriority mode : {IkPriority::kTipFirst, IkPriority::kWeighted}) {
      sink += detail::solve_increment(rig.solvers(mode), jac, (1.0 + i) * dx, q, kDt).dq.sum();
    }
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace teleop::control
