// Stage 5 of TeleopController::step(), the orientation (teleop_controller_orientation.hpp): the
// desired rotation from the master's, the tool alignment of a constrain axis, and the increment.
#include "teleop_controller_orientation.hpp"

#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

Vector3 TeleopController::orientation_increment(const Matrix3& rm, const Isometry3& feedback,
                                                bool anchored, double dt, Matrix3& r_des) noexcept {
  r_des = anchor_.slave_rotation;
  if (!config_.mapping.lock_orientation) {
    r_des = detail::desired_rotation(config_.mapping.registration, rm, anchor_.rotation_tail,
                                     rotation_memo_);
  }
  // The error at the start of the period. With commanded feedback it is the previous output's
  // error_slave rotation (the same rotations, bit for bit): taken from there when the feedback
  // pose is the very evaluation that error was computed on.
  const bool reuse = orientation_error_evaluation_ != 0 &&
                     orientation_error_evaluation_ == kinematics_.evaluation &&
                     &feedback == &kinematics_.pose;
  const Vector3 error_prev =
      reuse ? orientation_error_ : detail::rotation_error(prev_desired_rotation_, feedback);
  if (fixtures_.aligns_tool()) {
    r_des = align_tool(r_des, anchored, dt);
  } else {
    align_rotation_.setIdentity();
  }
  Vector3 dphi = detail::rotation_increment(
      r_des, prev_desired_rotation_, error_prev,
      detail::orientation_pole_step(config_.mapping.orientation_gain_per_s, dt), rotation_memo_);
  prev_desired_rotation_ = r_des;
  orientation_error_evaluation_ = 0;  // the output stage takes it against the new R_des
  return dphi;
}

}  // namespace teleop::control
