// TeleopController::step(), its stages in order (docs/architecture.md, "Control and guard"), each
// in teleop_controller_<stage>.cpp with its pure parts in the private header of the same name:
//   1 master filter (_master) -> 2 anchor (clutch, increment control; _anchor) -> 3 translation
//   reference (latency compensation, eq. 4; _translation) -> 4 fixtures (the references through
//   them, the PD law of eq. 8; _fixtures) -> 5 orientation (_orientation) -> 6 IK with limits
//   (workspace box, eq. 3, joint limits, tip speed; _ik) -> 7 slave filter (_slave.hpp) ->
//   8 fixture guard (_fixtures) -> 9 outputs (_output).
// noexcept and allocation-free. Also reset(), set_scale() and the kinematics kept between steps.
#include "teleop/control/teleop_controller.hpp"

#include <algorithm>
#include <cmath>

#include "teleop_controller_fixtures.hpp"
#include "teleop_controller_same_bits.hpp"
#include "teleop_controller_slave.hpp"
#include "teleop_controller_translation.hpp"

namespace teleop::control {

void TeleopController::reset(const JointVector& measured) noexcept {
  for (int i = 0; i < kSlaveJoints; ++i) {
    if (std::isfinite(measured[i])) {
      q_out_[i] = std::clamp(measured[i], limits_.position_min[i], limits_.position_max[i]);
    }
  }
  q_int_ = q_out_;
  slave_filter_.reset(q_out_);
  tip_out_ = kinematics_at(q_out_).pose.translation();
  engaged_ = false;
  need_anchor_ = true;
  refine_left_s_ = 0.0;  // the filter restarts at the next sample, and its smoother with it
  filters_primed_ = false;
}

bool TeleopController::set_scale(const Vector3& scale) noexcept {
  if (!scale.allFinite() || !(scale.array() > 0.0).all()) {
    return false;
  }
  config_.mapping.k = scale;
  need_anchor_ = true;
  return true;
}

bool TeleopController::input_valid(const StepInput& in, double& orientation_norm) const noexcept {
  if (!in.master_position.allFinite() || !in.measured_joints.allFinite()) {
    return false;
  }
  if (!in.master_orientation.coeffs().allFinite()) {
    return false;
  }
  orientation_norm = in.master_orientation.norm();
  const double qn = orientation_norm;
  if (!(qn > 0.5 && qn < 1.5)) {
    return false;
  }
  if (in.has_master_velocity && !in.master_velocity.allFinite()) {
    return false;
  }
  return std::isfinite(in.dt_s) && in.dt_s > 0.0 && in.dt_s <= config_.max_dt_s;
}

const TeleopController::Kinematics& TeleopController::kinematics_at(const JointVector& q) noexcept {
  if (!(q.array() == kinematics_.q.array()).all()) {  // NaN never compares equal: recomputed
    kinematics_.q = q;
    chain_.forward_and_jacobian(q, kinematics_.pose, kinematics_.jacobian);
    ++kinematics_.evaluation;
    kinematics_.held_manipulability = -1.0;
  }
  return kinematics_;
}

const Isometry3& TeleopController::measured_pose(const JointVector& q,
                                                 Isometry3& storage) const noexcept {
  // The kept kinematics when they are at these very joints (the pose of forward() and of
  // forward_and_jacobian() is the same, bit for bit), else one forward kinematics.
  if (detail::same_bits(q, kinematics_.q)) {
    storage = kinematics_.pose;
  } else {
    storage = chain_.forward(q);
  }
  return storage;
}

StepOutput TeleopController::step(const StepInput& in) noexcept {
  double orientation_norm = 0.0;
  if (!input_valid(in, orientation_norm)) {
    return hold(true);
  }
  const double dt = in.dt_s;

  // 1. Master filter (runs whether or not the clutch is engaged, so it is settled at engagement).
  const Vector3 pm = filter_master(in.master_position, dt);
  if (!in.engaged) {
    return disengage(pm);
  }
  // The unit master rotation (= master_orientation.normalized(), its norm already taken).
  const Matrix3 rm =
      Quaternion(in.master_orientation.coeffs() / orientation_norm).toRotationMatrix();
  StepOutput out;
  out.flags.engaged = true;
  out.master_filtered = pm;

  // 2. Anchor. The step starts from the kinematics of the integrated command (kept from the
  // previous step's output); the PD law compares against it or against the measured pose. With
  // commanded feedback `feedback` is the kept pose itself: read only before stage 8 changes it.
  const Kinematics& start = kinematics_at(q_int_);
  const bool commanded_feedback = config_.slave.feedback == FeedbackSource::kCommanded;
  Isometry3 measured_storage;
  const Isometry3& feedback =
      commanded_feedback ? start.pose : measured_pose(in.measured_joints, measured_storage);
  out.flags.anchored = anchor(pm, rm, feedback, dt);

  // 3. Translation reference: the (predicted) master's displacements from the anchor, eq. (4).
  const detail::MasterDisplacement d = translation_reference(in, pm, out.flags.anchored);

  // 4. Fixtures: the references through them (fixtures.hpp), then the PD law, eq. (8).
  const detail::ShapedReference s =
      shape_reference(d, feedback.translation(), out.flags.anchored, dt);
  out.flags.fixture_limited = s.limited;
  const Vector3 dp = detail::pd_translation(s.now, s.prev, s.pd, feedback.translation(),
                                            detail::pd_pole_step(pd_pole_per_s_, dt));

  // 5. Orientation: R_des (and the tool alignment), the log-map PD law.
  Matrix3 r_des;
  const Vector3 dphi = orientation_increment(rm, feedback, out.flags.anchored, dt, r_des);

  // 6. IK with limits: workspace box, eq. (3), joint limits, tip speed; integrated into q_int_.
  LimitFlags lf;
  if (!integrate(start, dp, dphi, s, dt, out, lf)) {
    StepOutput held = hold(true);
    held.master_filtered = pm;
    return held;
  }

  // 7. Slave filter, then the limits again against the previous output.
  const detail::SlaveStage slave = detail::filter_slave(slave_filter_, limits_, tip_limiter_,
                                                        chain_, q_int_, q_out_, tip_out_, dt);
  out.flags.tip_speed_limited = slave.tip_speed_limited || out.flags.tip_speed_limited;
  const LimitFlags& lf2 = slave.limits;

  // 8. Fixture guard: the tip's move must be admissible.
  JointVector q_new = slave.command;
  out.flags.fixture_guarded = guard_fixtures(q_new);
  out.increment = q_new - q_out_;
  q_out_ = q_new;

  // 9. Outputs.
  report(in, d, commanded_feedback ? nullptr : &feedback, r_des, out);
  out.flags.velocity_limited = lf.velocity || lf2.velocity;
  out.flags.increment_limited = lf.increment || lf2.increment;
  out.flags.position_limited = lf.position || lf2.position;
  return out;
}

}  // namespace teleop::control
