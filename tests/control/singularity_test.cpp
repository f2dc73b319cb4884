// Passing through and near the PUMA wrist singularity (q5 = 0): no NaN, joint velocities within
// their limits, damping active near it, tracking recovered after it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "closed_loop.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 0.001;

struct SingularRun {
  double max_speed_ratio{0.0};
  int near_singular_cycles{0};
  int velocity_limited_cycles{0};
  double min_manipulability{1e9};
  double max_error_far_m{0.0};  ///< command error while |q5| > 0.2 on the way out
  double final_error_m{0.0};
  double final_orientation_error_rad{0.0};
  bool finite{true};
};

/// The reference is a joint-space path q(t) from q5 = +q5_start to -q5_start (through q5 = 0),
/// mapped to the master: position FK_p(q(t)) - FK_p(q0), orientation FK_R(q(t)) FK_R(q0)^T.
SingularRun run_through_wrist(double q5_start, double duration_s) {
  const ChainDescription desc = robots::puma560_like();
  const SerialChain chain(desc);
  TeleopControllerConfig config;
  TeleopController controller(desc, config);
  JointVector q0 = test::puma_nominal();
  q0[4] = q5_start;
  controller.reset(q0);
  const Isometry3 x0 = chain.forward(q0);
  SingularRun r;
  const int steps = static_cast<int>(duration_s / kDt);
  const int hold_steps = 1000;  // hold the end pose for 1 s to let tracking recover
  for (int s = 0; s <= steps + hold_steps; ++s) {
    const double u = std::min(1.0, static_cast<double>(s) / steps);
    const double shape = 0.5 - 0.5 * std::cos(std::numbers::pi * u);
    JointVector q = q0;
    q[4] = q5_start * (1.0 - 2.0 * shape);
    q[3] = q0[3] + 0.3 * shape;  // also turn joints 4 and 6 so the wrist must reorganise
    q[5] = q0[5] - 0.3 * shape;
    const Isometry3 x = chain.forward(q);
    StepInput in;
    in.master_position = x.translation() - x0.translation();
    in.master_orientation = Quaternion(x.linear() * x0.linear().transpose());
    in.engaged = true;
    in.measured_joints = controller.command();
    in.dt_s = kDt;
    const StepOutput out = controller.step(in);
    r.finite = r.finite && out.joint_command.allFinite() && out.error_slave.allFinite();
    for (int i = 0; i < kSlaveJoints; ++i) {
      r.max_speed_ratio = std::max(r.max_speed_ratio, std::abs(out.increment[i]) / kDt /
                                                          controller.limits().velocity_max[i]);
    }
    r.near_singular_cycles += out.flags.near_singular ? 1 : 0;
    r.velocity_limited_cycles += out.flags.velocity_limited ? 1 : 0;
    r.min_manipulability = std::min(r.min_manipulability, out.manipulability);
    const Isometry3 xc = chain.forward(out.joint_command);
    const double err = (xc.translation() - x.translation()).norm();
    if (s < steps / 4) {
      r.max_error_far_m = std::max(r.max_error_far_m, err);
    }
    r.final_error_m = err;
    r.final_orientation_error_rad = Eigen::AngleAxisd(xc.linear() * x.linear().transpose()).angle();
  }
  return r;
}

TEST(Singularity, PassingThroughTheWristSingularityStaysFiniteAndWithinLimits) {
  const SingularRun r = run_through_wrist(0.3, 2.0);
  std::printf(
      "through wrist singularity (q5 0.3 -> -0.3 rad in 2 s): min |det J| %.2e, "
      "near-singular cycles %d, velocity-limited cycles %d, max |qdot|/limit %.4f, "
      "final error %.2e mm / %.2e rad\n",
      r.min_manipulability, r.near_singular_cycles, r.velocity_limited_cycles, r.max_speed_ratio,
      r.final_error_m * 1e3, r.final_orientation_error_rad);
  EXPECT_TRUE(r.finite);
  EXPECT_LE(r.max_speed_ratio, 1.0 + 1e-9);
  EXPECT_GT(r.near_singular_cycles, 0);
  EXPECT_LT(r.min_manipulability, 1e-3);
  EXPECT_LE(r.max_error_far_m, 1e-5);
  // After the singularity the DLS error is corrected by the PD term.
  EXPECT_LE(r.final_error_m, 1e-5);
  EXPECT_LE(r.final_orientation_error_rad, 1e-5);
}

class AtOrNearSingularity : public ::testing::TestWithParam<double> {};

TEST_P(AtOrNearSingularity, StaysFiniteAndWithinVelocityLimits) {
  const ChainDescription desc = robots::puma560_like();
  TeleopController controller(desc, TeleopControllerConfig{});
  JointVector q0 = test::puma_nominal();
  q0[4] = GetParam();  // 0 = exactly singular: joints 4 and 6 aligned
  controller.reset(q0);
  double max_ratio = 0.0;
  bool finite = true;
  bool flagged = false;
  for (int s = 0; s < 2000; ++s) {
    StepInput in;
    const double t = s * kDt;
    in.master_position = Vector3(0.02 * std::sin(3.0 * t), 0.01 * t, 0.0);
    // Ask for a rotation about the singular direction too.
    in.master_orientation = Quaternion(Eigen::AngleAxisd(1.5 * t, Vector3::UnitY()));
    in.engaged = true;
    in.measured_joints = controller.command();
    in.dt_s = kDt;
    const StepOutput out = controller.step(in);
    finite = finite && out.joint_command.allFinite();
    flagged = flagged || out.flags.near_singular;
    for (int i = 0; i < kSlaveJoints; ++i) {
      max_ratio = std::max(max_ratio,
                           std::abs(out.increment[i]) / kDt / controller.limits().velocity_max[i]);
    }
  }
  std::printf("wrist at q5 = %.3f rad: max |qdot|/limit %.4f, near-singular flagged %d\n",
              GetParam(), max_ratio, flagged);
  EXPECT_TRUE(finite);
  EXPECT_TRUE(flagged);
  EXPECT_LE(max_ratio, 1.0 + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Wrist, AtOrNearSingularity, ::testing::Values(0.0, 0.01, 0.03));

TEST(Singularity, DampingRisesAsManipulabilityFalls) {
  const DampedLeastSquares dls(0.05, 0.005);
  const SerialChain chain(robots::puma560_like());
  JointVector q = test::puma_nominal();
  double previous_damping = -1.0;
  for (const double q5 : {0.5, 0.05, 0.02, 0.005, 0.0}) {
    q[4] = q5;
    Vector6 dx;
    dx << 0.0, 0.0, 0.0, 0.01, 0.0, 0.0;
    const DlsResult r = dls.solve(chain.jacobian(q), dx);
    EXPECT_TRUE(r.dq.allFinite());
    EXPECT_GE(r.damping, previous_damping);
    previous_damping = r.damping;
  }
  EXPECT_NEAR(previous_damping, 0.05, 1e-12);  // full damping at |det J| = 0
  // Away from singularities the solve is the exact inverse.
  q = test::puma_nominal();
  Vector6 dx;
  dx << 0.001, -0.002, 0.0005, 0.01, 0.0, -0.02;
  const DlsResult r = dls.solve(chain.jacobian(q), dx);
  EXPECT_EQ(r.damping, 0.0);
  EXPECT_LE((chain.jacobian(q) * r.dq - dx).norm(), 1e-14);
}

}  // namespace
}  // namespace teleop::control
