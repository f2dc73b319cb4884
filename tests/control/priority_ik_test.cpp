// Tip-first task-priority IK with the joint limits inside the solver (priority_ik.hpp), on both
// robot models, in a kinematic closed loop (q += dq each 1 ms step, the tip held by a proportional
// correction of its drift, as the controller does with commanded feedback). Judged by forward
// kinematics, not by the solver's own report: the tip's displacement, the joints against their
// limits, the orientation error. "Before" is the former path: one damped least-squares solve of
// the 6-D demand, then the joint limits applied after it (apply_joint_limits).
#include "teleop/control/priority_ik.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <alloc_counter.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "teleop/control/dls_ik.hpp"
#include "teleop/control/joint_limits.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 1e-3;

constexpr double kTipGain = 0.3;  ///< per-step correction of the tip's drift (the paper's Kp)

JointLimits limits_of(const SerialChain& chain) {
  JointLimits l;
  l.position_min = chain.position_min();
  l.position_max = chain.position_max();
  l.velocity_max = chain.velocity_max();
  l.max_increment = JointVector::Constant(0.005);
  return l;
}

/// The angle of the rotation between two orientations [rad].
double angle_between(const Matrix3& a, const Matrix3& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

/// A configuration well inside the limits and away from singularities: the PUMA-like arm's
/// nominal pose of the closed-loop tests; the puncture arm bent at shoulder, elbow and wrist.
JointVector nominal_configuration(const SerialChain& chain) {
  JointVector q;
  if (chain.name() == "puma560_like") {
    q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  } else {
    q << 0.2, -0.4, 0.8, 0.3, 0.2, 0.06;
  }
  return q;
}

struct LimitRun {
  double tip_moved_m{0.0};  ///< max |tip - tip at start|
  double final_orientation_error_rad{0.0};
  double max_orientation_error_rad{0.0};
  bool joint_reached_limit{false};                ///< the driven joint ended at its limit
  bool within_limits{true};                       ///< no joint ever past a position limit
  bool orientation_reported{false};               ///< the solver said orientation was limited
  int reported_joint{-1};                         ///< the joint it named first
  bool reported_driven_at_position_limit{false};  ///< it named the driven joint's position limit
};

/// Drives joint `joint` towards its `upper` or lower limit with a rotation-only demand (the tip
/// held): a rotation about a fixed axis (see below) for 3 s.
/// `priority`: the new solver; otherwise the former DLS + limits after it.
LimitRun rotate_into_limit(const ChainDescription& desc, const JointVector& q0, int joint,
                           bool upper, bool priority) {
  const SerialChain chain(desc);
  const JointLimits lim = limits_of(chain);
  const PriorityIk ik(PriorityIkConfig{});
  const DampedLeastSquares dls(0.02, 0.001);
  JointVector q = q0;
  const Isometry3 x0 = chain.forward(q0);
  Matrix3 r_des = x0.linear();
  Vector3 w = Vector3::Zero();
  LimitRun run;
  for (int k = 0; k < 3000; ++k) {
    Isometry3 x;
    Matrix6 jac;
    chain.forward_and_jacobian(q, x, jac);
    if (k == 0) {
      // A rotation about a fixed axis at a fixed rate: the one that, at the start, moves `joint`
      // at +-rate with the tip fixed and the smallest |w| (joint rates of a pure rotation:
      // dq = J^-1 [0; w], so w along row `joint` of J^-1's rotational block).
      const Vector3 row = jac.inverse().block<1, 3>(joint, 3).transpose();
      constexpr double kRate = 0.5;
      if (row.squaredNorm() > 1e-12) {
        w = (upper ? 1.0 : -1.0) * kRate * row / row.squaredNorm();
        w *= std::min(1.0, 2.0 / w.norm());  // at most 2 rad/s of tool rotation
      }
    }
    r_des = Eigen::AngleAxisd(w.norm() * kDt, w.norm() > 0 ? w.normalized() : Vector3::UnitZ())
                .toRotationMatrix() *
            r_des;
    Vector6 dx;
    dx.head<3>() = kTipGain * (x0.translation() - x.translation());
    const Eigen::AngleAxisd err(r_des * x.linear().transpose());
    dx.tail<3>() = err.angle() * err.axis();
    JointVector dq;
    if (priority) {
      const PriorityIkResult r = ik.solve(jac, dx, step_bounds(lim, q, kDt));
      dq = r.dq;
      if (r.orientation.limited && !run.orientation_reported) {
        run.orientation_reported = true;
        run.reported_joint = r.orientation.limit_joint;
      }
      if (r.orientation.limited && r.orientation.limit_joint == joint &&
          r.orientation.limit_position && r.orientation.limit_upper == upper) {
        run.reported_driven_at_position_limit = true;
      }
    } else {
      dq = dls.solve(jac, dx).dq;
      apply_joint_limits(lim, q, kDt, dq);
    }
    q += dq;
    run.within_limits = run.within_limits && within_position_limits(lim, q);
    const Isometry3 xn = chain.forward(q);
    run.tip_moved_m = std::max(run.tip_moved_m, (xn.translation() - x0.translation()).norm());
    run.final_orientation_error_rad = angle_between(r_des, xn.linear());
    run.max_orientation_error_rad =
        std::max(run.max_orientation_error_rad, run.final_orientation_error_rad);
  }
  const double limit = upper ? lim.position_max[joint] : lim.position_min[joint];
  run.joint_reached_limit = std::abs(q[joint] - limit) < 1e-6;

  return run;
}

TEST(PriorityIk, RotationIntoEveryJointLimitLeavesTheTipWhereItIs) {
  std::printf(
      "| robot | joint | limit | reached | tip moved before [mm] | after [mm] | orientation error "
      "after [deg] | joint reported first |\n|---|---|---|---|---|---|---|---|\n");
  int driven = 0;
  int named = 0;
  for (const ChainDescription& desc : {robots::puma560_like(), robots::puncture_arm()}) {
    const SerialChain chain(desc);
    for (int j = 0; j < kSlaveJoints; ++j) {
      for (const bool upper : {false, true}) {
        // Start 0.2 rad (or a quarter of the range) short of the limit, the others nominal; if
        // another limit stops the rotation first, start closer (0.1, 0.05, 0.02 rad).
        const double span = chain.position_max()[j] - chain.position_min()[j];
        JointVector q0;
        LimitRun after;
        for (const double gap : {0.2, 0.1, 0.05, 0.02}) {
          q0 = nominal_configuration(chain);
          const double g = std::min(gap, 0.25 * span);
          q0[j] = upper ? chain.position_max()[j] - g : chain.position_min()[j] + g;
          after = rotate_into_limit(desc, q0, j, upper, true);
          if (after.joint_reached_limit) {
            break;
          }
        }
        const LimitRun before = rotate_into_limit(desc, q0, j, upper, false);
        driven += after.joint_reached_limit ? 1 : 0;
        std::printf("| %s | %d | %s | %s | %.3f | %.5f | %.2f | %d |\n", chain.name().c_str(),
                    j + 1, upper ? "upper" : "lower", after.joint_reached_limit ? "yes" : "no",
                    before.tip_moved_m * 1e3, after.tip_moved_m * 1e3,
                    after.final_orientation_error_rad * 180.0 / 3.14159265358979,
                    after.reported_joint + 1);
        // Whichever limit stops the rotation (the driven joint's, or another joint's position
        // or velocity limit on the way), the tip stays, no joint passes a limit, and the
        // orientation is reported limited naming the joint.
        EXPECT_TRUE(after.within_limits) << chain.name() << " joint " << j + 1;
        EXPECT_LE(after.tip_moved_m, 0.01e-3) << chain.name() << " joint " << j + 1;
        if (after.joint_reached_limit) {
          // Reported limited; named by the driven joint's position limit unless another joint
          // (e.g. the puncture arm's slow insertion axis at its velocity limit) limited it first.
          EXPECT_TRUE(after.orientation_reported) << chain.name() << " joint " << j + 1;
          named += after.reported_driven_at_position_limit ? 1 : 0;
          EXPECT_GT(after.final_orientation_error_rad, 1e-3) << "the limit stopped the rotation";
        }
        if (after.max_orientation_error_rad > 1e-3) {
          EXPECT_TRUE(after.orientation_reported) << chain.name() << " joint " << j + 1;
        }
      }
    }
  }
  // Most of the 24 cases drive the joint itself into its limit (the others meet another limit on
  // the way).
  std::printf("driven into the limit itself: %d of 24; named as the cause: %d\n", driven, named);
  EXPECT_GE(driven, 20);
  EXPECT_GE(named, 12);
}

// Translation-only demands that drive each joint towards each limit, the orientation held: until
// the first limit acts the orientation holds within 0.01 deg; at every step the secondary task
// never increases the primary's error over the primary-only solution of the same step.
TEST(PriorityIk, TranslationAgainstLimitsKeepsOrientationWhileFreeAndNeverTradesTheTip) {
  const PriorityIk ik(PriorityIkConfig{});
  int limited_runs = 0;
  double worst_free_orientation_deg = 0.0;
  for (const ChainDescription& desc : {robots::puma560_like(), robots::puncture_arm()}) {
    const SerialChain chain(desc);
    const JointLimits lim = limits_of(chain);
    for (int j = 0; j < kSlaveJoints; ++j) {
      for (const bool upper : {false, true}) {
        JointVector q = nominal_configuration(chain);
        const double span = chain.position_max()[j] - chain.position_min()[j];
        q[j] = upper ? chain.position_max()[j] - std::min(0.1, 0.25 * span)
                     : chain.position_min()[j] + std::min(0.1, 0.25 * span);
        const Isometry3 x0 = chain.forward(q);
        Vector3 x_des = x0.translation();
        bool any_limit = false;
        for (int k = 0; k < 2000; ++k) {
          Isometry3 x;
          Matrix6 jac;
          chain.forward_and_jacobian(q, x, jac);
          const Vector3 row = jac.inverse().block<1, 3>(j, 0).transpose();
          if (row.squaredNorm() > 1e-12) {
            Vector3 v = (upper ? 0.3 : -0.3) * row / row.squaredNorm();
            v *= std::min(1.0, 0.1 / v.norm());  // at most 0.1 m/s
            x_des += v * kDt;
          }
          Vector6 dx;
          dx.head<3>() = x_des - x.translation();
          const Eigen::AngleAxisd err(x0.linear() * x.linear().transpose());
          dx.tail<3>() = err.angle() * err.axis();
          const JointStepBounds box = step_bounds(lim, q, kDt);
          const PriorityIkResult r = ik.solve(jac, dx, box);
          const PriorityIkResult tip_only = ik.solve_tip_only(jac, dx.head<3>(), box);
          ASSERT_LE(r.tip.residual, tip_only.tip.residual + 1e-9)
              << chain.name() << " joint " << j + 1 << " step " << k;
          any_limit = any_limit || r.tip.limited || r.orientation.limited;
          q += r.dq;
          ASSERT_TRUE(within_position_limits(lim, q));
          if (!any_limit) {
            const double e = angle_between(x0.linear(), chain.forward(q).linear());
            worst_free_orientation_deg = std::max(worst_free_orientation_deg, e * 180.0 / 3.14159);
          }
        }
        limited_runs += any_limit ? 1 : 0;
      }
    }
  }
  std::printf("orientation error before any limit acted: max %.5f deg; %d of 24 runs met a limit\n",
              worst_free_orientation_deg, limited_runs);
  EXPECT_LE(worst_free_orientation_deg, 0.01);
  EXPECT_GE(limited_runs, 12);
}

// 10 000 random demands from random configurations inside the limits (seeded): no joint beyond a
// position or velocity limit, no NaN, the primary's error never above the primary-only solution's,
// and without limits in the way and away from singularities the exact solution J^-1 dx.
TEST(PriorityIk, RandomDemandsStayInsideTheLimitsAndNeverTradeTheTip) {
  const PriorityIk ik(PriorityIkConfig{});
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  int limited = 0;
  int exact_checked = 0;
  double worst_exact = 0.0;
  double worst_box = 0.0;
  for (int n = 0; n < 10000; ++n) {
    const SerialChain chain(n % 2 == 0 ? robots::puma560_like() : robots::puncture_arm());
    const JointLimits lim = limits_of(chain);
    JointVector q;
    for (int i = 0; i < kSlaveJoints; ++i) {
      q[i] = lim.position_min[i] + u(rng) * (lim.position_max[i] - lim.position_min[i]);
    }
    Isometry3 x;
    Matrix6 jac;
    chain.forward_and_jacobian(q, x, jac);
    Vector6 dx;
    const double size = std::pow(10.0, -5.0 + 3.0 * u(rng));  // 10 um .. 10 mm per step
    for (int i = 0; i < 6; ++i) {
      dx[i] = size * g(rng) * (i < 3 ? 1.0 : 10.0);
    }
    const JointStepBounds box = step_bounds(lim, q, kDt);
    const PriorityIkResult r = ik.solve(jac, dx, box);
    const PriorityIkResult tip_only = ik.solve_tip_only(jac, dx.head<3>(), box);
    ASSERT_TRUE(r.dq.allFinite()) << n;
    for (int i = 0; i < kSlaveJoints; ++i) {
      worst_box = std::max({worst_box, r.dq[i] - box.upper[i], box.lower[i] - r.dq[i]});
      ASSERT_LE(std::abs(r.dq[i]), lim.velocity_max[i] * kDt + 1e-15) << n;
    }
    ASSERT_TRUE(within_position_limits(lim, q + r.dq)) << n;
    ASSERT_LE(r.tip.residual, tip_only.tip.residual + 1e-9) << n;  // to 1 nm
    limited += r.tip.limited || r.orientation.limited ? 1 : 0;
    if (!r.tip.limited && !r.orientation.limited && !r.damped) {
      const JointVector exact = jac.partialPivLu().solve(dx);
      const double rel = (r.dq - exact).norm() / (1e-12 + exact.norm());
      worst_exact = std::max(worst_exact, rel);
      ++exact_checked;
    }
  }
  std::printf(
      "10000 random demands: %d limited; worst box excess %.3g; %d unconstrained, worst relative "
      "difference from J^-1 dx %.3g\n",
      limited, worst_box, exact_checked, worst_exact);
  EXPECT_LE(worst_box, 0.0);
  EXPECT_GE(limited, 1000);
  EXPECT_GE(exact_checked, 1000);
  EXPECT_LE(worst_exact, 1e-8);
}

TEST(PriorityIk, SolvesWithoutAllocatingAndRefusesBadParameters) {
  const SerialChain chain(robots::puma560_like());
  const PriorityIk ik(PriorityIkConfig{});
  JointVector q = nominal_configuration(chain);
  q[4] = 0.0;  // on the wrist singularity
  const Matrix6 jac = chain.jacobian(q);
  Vector6 dx;
  dx << 1e-4, -2e-4, 1e-4, 0.01, 0.02, -0.01;
  const JointStepBounds box = step_bounds(limits_of(chain), q, kDt);
  const std::uint64_t before = teleop::test::allocation_count();
  const PriorityIkResult r = ik.solve(jac, dx, box);
  EXPECT_EQ(teleop::test::allocation_count(), before);
  EXPECT_TRUE(r.dq.allFinite());
  EXPECT_TRUE(r.damped);
  Vector6 bad = dx;
  bad[3] = std::nan("");
  EXPECT_TRUE(ik.solve(jac, bad, box).dq.isZero());
  PriorityIkConfig c;
  c.singular_value_threshold = -1.0;
  EXPECT_EQ(validate(c).at(0).field, "singular_value_threshold");
  EXPECT_THROW(PriorityIk{c}, ParameterError);
}

// The case that showed the problem, through the whole controller: the embedded default's start
// posture and settings with the orientation mapping on; the stylus tip holds still while the stylus
// turns 90 deg about the master x axis in 0.2 s, then holds for 1.2 s. Tip first: the commanded tip
// stays (<= 0.01 mm) and the step names the joint that stopped the orientation; weighted (the
// former solver): the tip is bent off to serve the orientation.
TEST(PriorityIk, StylusTurnIntoTheWristLimitLeavesTheTipInTheController) {
  JointVector home;
  home << 0.0, -0.7, -0.2, 0.0, 1.2, 0.0;  // config/teleopd.yaml slave.home
  const SerialChain chain(robots::puma560_like());
  const Vector3 tip0 = chain.forward(home).translation();
  std::printf(
      "| solver | commanded tip moved, max / at the end [mm] | orientation short of the "
      "stylus at the end [deg] | orientation limited by |\n|---|---|---|---|\n");
  for (const IkPriority priority : {IkPriority::kWeighted, IkPriority::kTipFirst}) {
    TeleopControllerConfig c;
    c.mapping.lock_orientation = false;
    c.slave.ik.damping_max_m = 0.02;
    c.slave.ik.manipulability_threshold = 0.001;
    c.slave.ik.priority = priority;
    TeleopController controller(robots::puma560_like(), c);
    controller.reset(home);
    double moved = 0.0;
    double end_moved = 0.0;
    double end_angle_deg = 0.0;
    TaskOutcome named;
    for (int k = 0; k <= 1400; ++k) {
      const double t = std::min(1.0, k / 200.0);
      StepInput in;
      in.master_position = Vector3(0.05, -0.02, 0.10);
      in.master_orientation =
          Quaternion(Eigen::AngleAxisd(t * 3.14159265358979 / 2.0, Vector3::UnitX()));
      in.engaged = true;
      in.measured_joints = controller.command();
      in.dt_s = kDt;
      const StepOutput out = controller.step(in);
      moved = std::max(moved, (out.commanded_pose.position - tip0).norm());
      end_moved = (out.commanded_pose.position - tip0).norm();
      end_angle_deg = out.error_slave.tail<3>().norm() * 180.0 / 3.14159265358979;
      if (out.orientation_outcome.limited) {
        named = out.orientation_outcome;
      }
    }
    const bool tip_first = priority == IkPriority::kTipFirst;
    char cause[64] = "(not reported by this solver)";
    if (named.limit_joint >= 0) {
      std::snprintf(cause, sizeof(cause), "joint %d (%s %s)", named.limit_joint + 1,
                    named.limit_upper ? "upper" : "lower",
                    named.limit_position ? "position limit" : "velocity limit");
    }
    std::printf("| %s | %.4f / %.4f | %.2f | %s |\n", tip_first ? "tip_first" : "weighted",
                moved * 1e3, end_moved * 1e3, end_angle_deg, cause);
    if (tip_first) {
      EXPECT_LE(moved, 0.01e-3);
      EXPECT_EQ(named.limit_joint, 4);  // joint 5, the wrist
      EXPECT_TRUE(named.limit_upper);
      EXPECT_TRUE(named.limit_position);
      EXPECT_GT(end_angle_deg, 1.0);  // the orientation stops short, as it must
    } else {
      EXPECT_GT(moved, 1e-3);  // the former solver bends the tip off by millimetres
    }
  }
}

// When even the tip's demand is infeasible, the tip stops in the infeasible direction only: with
// four joints held at their limits (a zero-width box) the two free joints give the tip the least-
// squares part of the demand (the residual is orthogonal to every direction they can move the tip
// in), not a scaled-down copy of it nor a drift elsewhere.
TEST(PriorityIk, AnInfeasibleTipDemandStopsOnlyInTheInfeasibleDirection) {
  const SerialChain chain(robots::puma560_like());
  const PriorityIk ik(PriorityIkConfig{});
  const JointVector q = nominal_configuration(chain);
  const Matrix6 jac = chain.jacobian(q);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst_orthogonality = 0.0;
  double worst_gain = 0.0;
  int checked = 0;
  for (int a = 0; a < kSlaveJoints; ++a) {
    for (int b = a + 1; b < kSlaveJoints; ++b) {
      // The pair's own singular values (an oracle apart from the solver): a pair with one below
      // the damping threshold (but not zero: joint 6 does not move the tip at all) is damped
      // least squares, not exact; it is left out.
      Eigen::Matrix<double, 3, 2> pair;
      pair << jac.block<3, 1>(0, a), jac.block<3, 1>(0, b);
      const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(pair);
      const double s2 = svd.singularValues()[1];
      if (s2 > 1e-9 && s2 < PriorityIkConfig{}.singular_value_threshold) {
        continue;
      }
      JointStepBounds box = step_bounds(limits_of(chain), q, kDt);
      for (int i = 0; i < kSlaveJoints; ++i) {
        if (i != a && i != b) {
          box.lower[i] = 0.0;
          box.upper[i] = 0.0;
        }
      }
      for (int n = 0; n < 10; ++n) {
        Vector3 dp(g(rng), g(rng), g(rng));
        dp *= 2e-5 / dp.norm();  // 20 um: well inside the free joints' velocity limits
        Vector6 dx;
        dx << dp, Vector3::Zero();
        const PriorityIkResult r = ik.solve(jac, dx, box);
        EXPECT_TRUE(r.tip.limited);
        const Vector3 residual = jac.topRows<3>() * r.dq - dp;
        for (const int j : {a, b}) {
          const Vector3 col = jac.block<3, 1>(0, j);
          if (col.norm() > 1e-9) {
            worst_orthogonality = std::max(worst_orthogonality,
                                           std::abs(col.dot(residual)) / (col.norm() * dp.norm()));
          }
        }
        for (int i = 0; i < kSlaveJoints; ++i) {
          if (i != a && i != b) {
            ASSERT_EQ(r.dq[i], 0.0);
          }
        }
        // What the tip did is the demand's projection: never more than the demand.
        worst_gain = std::max(worst_gain, (jac.topRows<3>() * r.dq).norm() / dp.norm());
        ++checked;
      }
    }
  }
  std::printf(
      "two free joints, %d cases: residual vs the free tip directions, worst |cos| %.3g; "
      "achieved / demanded at most %.4f\n",
      checked, worst_orthogonality, worst_gain);
  EXPECT_GE(checked, 100);
  EXPECT_LE(worst_orthogonality, 1e-6);
  EXPECT_LE(worst_gain, 1.0 + 1e-9);
}

}  // namespace
}  // namespace teleop::control
