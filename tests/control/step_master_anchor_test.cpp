// Stages 1, 2 and 9 of TeleopController::step() through the public interface, and the kinematics
// the step keeps between cycles: the master filter primes on the first sample and runs while the
// clutch is out; the anchor is taken once per engagement and that step holds; the anchor
// refinement's bound (control/src/teleop_controller_anchor.hpp); the references of the outputs
// against eq. (9) in closed form; forward() and forward_and_jacobian() give the same pose bit for
// bit (the step reuses one for the other).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop_controller_anchor.hpp"

namespace teleop::control {
namespace {

JointVector puma_nominal() {
  JointVector q;
  q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  return q;
}

template <class M>
bool same_bits(const M& a, const M& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

StepInput engaged_at(const Vector3& master) {
  StepInput in;
  in.engaged = true;
  in.dt_s = 0.001;
  in.master_position = master;
  in.measured_joints = puma_nominal();
  return in;
}

TEST(StepKinematics, ForwardAndForwardWithJacobianGiveTheSamePose) {
  std::mt19937_64 rng(3);
  for (const ChainDescription& d : {robots::puma560_like(), robots::puncture_arm()}) {
    const SerialChain chain(d);
    for (int i = 0; i < 2000; ++i) {
      JointVector q;
      for (int j = 0; j < kSlaveJoints; ++j) {
        std::uniform_real_distribution<double> u(chain.position_min()[j], chain.position_max()[j]);
        q[j] = u(rng);
      }
      Isometry3 pose;
      Matrix6 jac;
      chain.forward_and_jacobian(q, pose, jac);
      ASSERT_TRUE(same_bits(chain.forward(q).matrix(), pose.matrix())) << chain.name() << " " << i;
    }
  }
}

TEST(StepMasterFilter, PrimesOnTheFirstSampleAndRunsWhileTheClutchIsOut) {
  TeleopControllerConfig c;
  c.filters.master.type = FilterKind::kMovingAverage;
  c.filters.master.order = 4;
  TeleopController controller(robots::puma560_like(), c);
  controller.reset(puma_nominal());
  StepInput in = engaged_at(Vector3(0.01, -0.02, 0.03));
  in.engaged = false;
  StepOutput out = controller.step(in);
  EXPECT_TRUE(same_bits(out.master_filtered, in.master_position));  // primed: the sample itself
  // Clutch out, then in: the window keeps filling, the mean of the last 4 samples (the first
  // fills the window).
  const Vector3 first = in.master_position;
  const Vector3 v(1e-3, 0.0, -2e-3);  // per step
  for (int k = 1; k <= 6; ++k) {
    in.master_position = first + k * v;
    in.engaged = k >= 3;
    out = controller.step(in);
    Vector3 mean = Vector3::Zero();
    for (int j = k - 3; j <= k; ++j) {
      mean += 0.25 * (first + std::max(j, 0) * v);
    }
    EXPECT_LT((out.master_filtered - mean).norm(), 1e-16) << k;
    EXPECT_EQ(out.flags.engaged, in.engaged);
  }
}

TEST(StepAnchor, OneAnchorPerEngagementAndThatStepHolds) {
  TeleopController controller(robots::puma560_like(), TeleopControllerConfig{});
  controller.reset(puma_nominal());
  int anchors = 0;
  JointVector previous = controller.command();
  for (int k = 0; k < 300; ++k) {
    StepInput in = engaged_at(Vector3(0.02 * std::sin(0.01 * k), 0.0, 0.01 * k * 1e-2));
    in.engaged = (k / 100) != 1;  // in, out, in
    const StepOutput out = controller.step(in);
    if (out.flags.anchored) {
      ++anchors;
      EXPECT_TRUE(k == 0 || k == 200) << k;
      EXPECT_EQ(out.increment, JointVector::Zero());
      EXPECT_TRUE(same_bits(out.joint_command, previous));
      EXPECT_EQ(out.prediction_horizon_s, 0.0);
    }
    previous = out.joint_command;
  }
  EXPECT_EQ(anchors, 2);
}

TEST(StepAnchor, RefinementMovesTheAnchorByAtMostItsBound) {
  const Vector3 seed(0.1, 0.2, 0.3);
  // Within the bound: onto the smoothed estimate.
  EXPECT_LT((detail::refined_anchor(seed, seed + Vector3(1e-4, -2e-4, 0.0), 5e-4) -
             (seed + Vector3(1e-4, -2e-4, 0.0)))
                .norm(),
            1e-17);
  // Beyond it: the same direction, 0.5 mm long (3-4-5 triangles, 0.75 mm and 5 mm away).
  for (const double away : {7.5e-4, 5e-3}) {
    const Vector3 far = detail::refined_anchor(seed, seed + away * Vector3(0.6, 0.8, 0.0), 5e-4);
    EXPECT_LT((far - (seed + Vector3(3e-4, 4e-4, 0.0))).norm(), 1e-16) << away;
  }
  // Not finite: the seed.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(detail::refined_anchor(seed, Vector3(nan, 0.0, 0.0), 5e-4), seed);
}

TEST(StepOutputs, ReferencesAreTheAnchoredSlavePointsOfTheMaster) {
  for (const bool filtered : {false, true}) {
    TeleopControllerConfig c;
    c.mapping.k = Vector3(2.0, 1.0, 4.0);
    if (filtered) {
      c.filters.master.type = FilterKind::kMovingAverage;
      c.filters.master.order = 8;
    }
    TeleopController controller(robots::puma560_like(), c);
    controller.reset(puma_nominal());
    const Vector3 xs0 = controller.chain().forward(puma_nominal()).translation();
    const Vector3 xm0(0.01, 0.02, -0.01);
    StepOutput out = controller.step(engaged_at(xm0));
    ASSERT_TRUE(out.flags.anchored);
    for (int k = 1; k <= 20; ++k) {
      const Vector3 raw = xm0 + k * Vector3(2e-4, -1e-4, 4e-4);
      out = controller.step(engaged_at(raw));
      // Xs0 + (X - Xm0) / k per axis, from the raw sample and from the filtered one.
      const Vector3 hand = xs0 + (raw - xm0).cwiseQuotient(c.mapping.k);
      const Vector3 ref = xs0 + (out.master_filtered - xm0).cwiseQuotient(c.mapping.k);
      EXPECT_LT((out.hand_reference_position - hand).norm(), 1e-16) << k;
      EXPECT_LT((out.reference_position - ref).norm(), 1e-16) << k;
      EXPECT_EQ(same_bits(out.hand_reference_position, out.reference_position), !filtered);
      // No latency compensation: the predicted and the shaped reference are the same point.
      EXPECT_TRUE(same_bits(out.predicted_reference_position, out.reference_position));
      EXPECT_TRUE(same_bits(out.shaped_reference_position, out.reference_position));
      EXPECT_LT((out.error_master - c.mapping.k.cwiseProduct(out.error_slave.head<3>())).norm(),
                1e-18);
    }
  }
}

}  // namespace
}  // namespace teleop::control
