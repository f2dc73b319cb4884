#pragma once
// Stage 6 of TeleopController::step(), the inverse kinematics with limits: the workspace box on
// the tip's demand, the inverse differential kinematics (eq. 3) tip first (PriorityIk, the joint
// limits inside the solver) or weighted (one damped least-squares solve, the limits after it), and
// the joint limits again as a guard. Pure (inline) functions; noexcept, allocation-free.
#include <algorithm>

#include "teleop/control/dls_ik.hpp"
#include "teleop/control/joint_limits.hpp"
#include "teleop/control/priority_ik.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control::detail {

/// Clips the translation `dp` [m] from the tip `p` [m] so that the tip never moves further out of
/// the box [lo, hi] [m]: per axis, a move past a face stops on it (or where it is, if already
/// outside); inward motion is always allowed. Returns true if anything was clipped.
inline bool clip_to_box(const Vector3& p, const Vector3& lo, const Vector3& hi,
                        Vector3& dp) noexcept {
  bool clipped = false;
  for (int i = 0; i < 3; ++i) {
    if (dp[i] > 0.0 && p[i] + dp[i] > hi[i]) {
      dp[i] = std::max(hi[i] - p[i], 0.0);
      clipped = true;
    } else if (dp[i] < 0.0 && p[i] + dp[i] < lo[i]) {
      dp[i] = std::min(lo[i] - p[i], 0.0);
      clipped = true;
    }
  }
  return clipped;
}

/// Adds to `flags` the joint limit that kept `task` from its demand: its limiting joint's
/// position limit, else its per-cycle increment limit when that is the tighter bound over
/// `dt_s` [s], else its velocity limit. Nothing when the task was not limited or names no joint.
inline void add_task_limit(const TaskOutcome& task, const JointLimits& limits, double dt_s,
                           LimitFlags& flags) noexcept {
  if (!task.limited || task.limit_joint < 0) {
    return;
  }
  const int j = task.limit_joint;
  if (task.limit_position) {
    flags.position = true;
  } else if (limits.max_increment[j] < limits.velocity_max[j] * dt_s) {
    flags.increment = true;
  } else {
    flags.velocity = true;
  }
}

/// The solvers of stage 6 and their settings (TeleopControllerConfig).
struct IkSolvers {
  const PriorityIk& priority;     ///< IkPriority::kTipFirst
  const DampedLeastSquares& dls;  ///< IkPriority::kWeighted
  const JointLimits& limits;      ///< the effective joint limits
  IkPriority mode{IkPriority::kTipFirst};
  double manipulability_threshold{0.0};  ///< w0 [m^3]: below it the step is near-singular
  double damping_max{0.0};               ///< lambda_max [m] reported when tip first damped
  double orientation_weight{1.0};        ///< kWeighted: weight of the orientation rows [m/rad]
};

/// What stage 6 made of one step's demand.
struct IkStage {
  JointVector dq{JointVector::Zero()};  ///< the joint increment [rad|m], within the limits
  LimitFlags limits{};                  ///< the joint limits that acted (solver and guard)
  double manipulability{0.0};           ///< |det J| [m^3]
  double damping{0.0};                  ///< the DLS lambda [m] (tip first: lambda_max if damped)
  bool near_singular{false};            ///< manipulability below the threshold
  TaskOutcome tip{};                    ///< tip first: what limited the tip
  TaskOutcome orientation{};            ///< tip first: what limited the orientation
};

/// Joint increment for the demand `dx` = [dp [m]; dphi [rad]] (base frame) at the Jacobian `jac`
/// of the joints `q` [rad|m], over `dt_s` [s], within the joint limits (see the file comment).
[[nodiscard]] inline IkStage solve_increment(const IkSolvers& solvers, const Matrix6& jac,
                                             const Vector6& dx, const JointVector& q,
                                             double dt_s) noexcept {
  IkStage out;
  if (solvers.mode == IkPriority::kTipFirst) {
    // Tip first, orientation in its null space, the limits inside the solver (priority_ik.hpp);
    // the limits after it only guard (they act on nothing the solver returns).
    const PriorityIkResult pr =
        solvers.priority.solve(jac, dx, step_bounds(solvers.limits, q, dt_s));
    out.dq = pr.dq;
    out.manipulability = pr.manipulability;
    out.near_singular = out.manipulability < solvers.manipulability_threshold;
    out.damping = pr.damped ? solvers.damping_max : 0.0;
    out.tip = pr.tip;
    out.orientation = pr.orientation;
    out.limits = apply_joint_limits(solvers.limits, q, dt_s, out.dq);
    add_task_limit(pr.tip, solvers.limits, dt_s, out.limits);
    add_task_limit(pr.orientation, solvers.limits, dt_s, out.limits);
    return out;
  }
  // Weighted: one damped least-squares solve of [J1; w J2] dq = [dp; w dphi], limits after.
  Matrix6 jw = jac;
  Vector6 dxw = dx;
  jw.bottomRows<3>() *= solvers.orientation_weight;
  dxw.tail<3>() *= solvers.orientation_weight;
  const DlsResult ik = solvers.dls.solve(jw, dxw);
  out.dq = ik.dq;
  out.manipulability = ik.manipulability;
  out.damping = ik.damping;
  out.near_singular = ik.near_singular;
  out.limits = apply_joint_limits(solvers.limits, q, dt_s, out.dq);
  return out;
}

}  // namespace teleop::control::detail
