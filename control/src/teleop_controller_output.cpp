// The last stage of TeleopController::step(), the outputs: the commanded pose, the errors after
// the step and the references (StepOutput); and what a held step reports.
#include <cmath>
#include <limits>

#include "teleop/control/teleop_controller.hpp"
#include "teleop_controller_fixtures.hpp"
#include "teleop_controller_orientation.hpp"
#include "teleop_controller_translation.hpp"

namespace teleop::control {

namespace {

Pose to_pose(const Isometry3& t) noexcept {
  Pose p;
  p.position = t.translation();
  p.orientation = Quaternion(t.linear());
  p.orientation.normalize();
  return p;
}

}  // namespace

StepOutput TeleopController::hold(bool invalid) noexcept {
  // Holding is exact: the integrator and the slave filter restart from the held output.
  q_int_ = q_out_;
  slave_filter_.reset(q_out_);
  need_anchor_ = true;
  stop_anchor_refinement();
  StepOutput out;
  out.joint_command = q_out_;
  out.increment.setZero();
  const Kinematics& kin = kinematics_at(q_out_);
  out.commanded_pose = to_pose(kin.pose);
  if (!(kinematics_.held_manipulability >= 0.0)) {  // once per evaluation: a hold repeats it
    kinematics_.held_manipulability = std::abs(kin.jacobian.determinant());
  }
  out.manipulability = kinematics_.held_manipulability;
  out.flags.held = true;
  out.flags.input_invalid = invalid;
  out.flags.engaged = false;
  // A held step tracks nothing: its references are NaN, never a zero that reads as a position.
  const Vector3 none = Vector3::Constant(std::numeric_limits<double>::quiet_NaN());
  out.reference_position = none;
  out.hand_reference_position = none;
  out.predicted_reference_position = none;
  out.shaped_reference_position = none;
  return out;
}

void TeleopController::report(const StepInput& in, const detail::MasterDisplacement& d,
                              const Isometry3* measured, const Matrix3& r_des,
                              StepOutput& out) noexcept {
  out.joint_command = q_out_;
  const Kinematics& kin = kinematics_at(q_out_);
  const Isometry3& x_out = kin.pose;
  tip_out_ = x_out.translation();
  out.commanded_pose = to_pose(x_out);
  const Vector3& xs0 = anchor_.slave_position;
  const Vector3& k = config_.mapping.k;
  out.reference_position = shaped(detail::slave_point(xs0, d.filtered, k));
  out.predicted_reference_position = detail::slave_point(xs0, d.predicted, k);
  out.shaped_reference_position = detail::same_bits(d.predicted, d.filtered)
                                      ? out.reference_position  // no prediction: the same point
                                      : shaped(out.predicted_reference_position);
  // Errors now (after this step): the new command against the reference it aims at (commanded
  // feedback), or the measured pose of this cycle against the reference of its own instant.
  const Isometry3& x_now = measured == nullptr ? x_out : *measured;
  const Vector3& aim = measured == nullptr ? out.shaped_reference_position : out.reference_position;
  const Vector3 e_slave = aim - x_now.translation();
  out.error_master = k.cwiseProduct(e_slave);
  const Vector3 e_rotation = detail::rotation_error(r_des, x_now);
  out.error_slave << e_slave, e_rotation;
  if (measured == nullptr) {  // the next step's orientation error at its start, if it starts here
    orientation_error_ = e_rotation;
    orientation_error_evaluation_ = kin.evaluation;
  }
  out.prediction_horizon_s = out.flags.anchored ? 0.0 : predictor_.horizon_s();
  // The hand's reference from the raw master sample: the filtered one's when they are the same
  // (no master filter) or translation is locked.
  if (config_.mapping.lock_translation ||
      detail::same_bits(in.master_position, out.master_filtered)) {
    out.hand_reference_position = out.reference_position;
  } else {
    const Vector3 dm_raw =
        config_.mapping.registration * (in.master_position - anchor_.master_position);
    out.hand_reference_position = shaped(detail::slave_point(xs0, dm_raw, k));
  }
}

}  // namespace teleop::control
