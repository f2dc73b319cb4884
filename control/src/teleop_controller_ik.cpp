// Stage 6 of TeleopController::step(), the inverse kinematics with limits
// (teleop_controller_ik.hpp): workspace box, eq. (3) tip first or weighted, joint limits, tip
// speed.
#include "teleop_controller_ik.hpp"

#include "teleop_controller_fixtures.hpp"

namespace teleop::control {

bool TeleopController::integrate(const Kinematics& start, const Vector3& dp, const Vector3& dphi,
                                 const detail::ShapedReference& s, double dt, StepOutput& out,
                                 LimitFlags& limits) noexcept {
  // Workspace box on the commanded tip.
  const Vector3 tip = start.pose.translation();
  Vector3 dp_box = dp;
  out.flags.workspace_limited = detail::clip_to_box(tip, config_.slave.workspace.min_m,
                                                    config_.slave.workspace.max_m, dp_box) ||
                                (s.limited && fixtures_.at_workspace_boundary(s.now_raw));
  Vector6 dx;
  dx << dp_box, dphi;
  if (out.flags.anchored) {
    dx.setZero();  // the anchoring step holds exactly (no rounding-level motion either)
  }
  // Inverse differential kinematics, eq. (3), and joint limits.
  const detail::IkSolvers solvers{priority_ik_,
                                  ik_,
                                  limits_,
                                  config_.slave.ik.priority,
                                  config_.slave.ik.manipulability_threshold,
                                  config_.slave.ik.damping_max_m,
                                  config_.slave.ik.orientation_weight};
  const detail::IkStage ik = detail::solve_increment(solvers, start.jacobian, dx, q_int_, dt);
  JointVector dq = ik.dq;
  out.manipulability = ik.manipulability;
  out.damping = ik.damping;
  out.flags.near_singular = ik.near_singular;
  out.tip_outcome = ik.tip;
  out.orientation_outcome = ik.orientation;
  out.flags.tip_limited = ik.tip.limited;
  out.flags.orientation_limited = ik.orientation.limited;
  limits = ik.limits;
  out.flags.tip_speed_limited = tip_limiter_.limit(chain_, tip, q_int_, dt, dq);
  const JointVector q_next = q_int_ + dq;
  if (!q_next.allFinite()) {
    return false;
  }
  q_int_ = q_next;
  return true;
}

}  // namespace teleop::control
