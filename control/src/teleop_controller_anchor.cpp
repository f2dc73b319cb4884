// Stage 2 of TeleopController::step(), the anchor (teleop_controller_anchor.hpp): the clutch out
// holds; an engaging step (or one after reset, set_scale, set_fixtures or a hold) takes the
// anchors Xm0, Rm0, Xs0, Rs0 (increment control: each stroke moves the slave from where it is);
// the master anchor is then refined while the tremor canceller's smoother settles.
#include "teleop_controller_anchor.hpp"

#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

StepOutput TeleopController::disengage(const Vector3& pm) noexcept {
  stop_anchor_refinement();
  engaged_ = false;
  prev_master_filtered_ = pm;
  prev_master_predicted_ = pm;
  StepOutput held = hold(false);
  held.master_filtered = pm;
  return held;
}

bool TeleopController::anchor(const Vector3& pm, const Matrix3& rm, const Isometry3& feedback,
                              double dt) noexcept {
  bool anchored = false;
  if (need_anchor_ || !engaged_) {
    take_anchor(pm, rm, feedback);
    predictor_.restart();
    anchored = true;
  }
  refine_anchor(pm, anchored, dt);
  engaged_ = true;
  return anchored;
}

void TeleopController::take_anchor(const Vector3& master_position, const Matrix3& master_rotation,
                                   const Isometry3& slave_pose) noexcept {
  anchor_.master_position = master_position;
  anchor_.master_rotation = master_rotation;
  anchor_.slave_position = slave_pose.translation();
  anchor_.slave_rotation = slave_pose.linear();
  anchor_.rotation_tail = master_rotation.transpose() * config_.mapping.registration.transpose() *
                          anchor_.slave_rotation;
  prev_master_filtered_ = master_position;
  prev_master_predicted_ = master_position;
  prev_desired_rotation_ = anchor_.slave_rotation;
  orientation_error_evaluation_ = 0;  // it was taken against the previous R_des
  need_anchor_ = false;
}

void TeleopController::refine_anchor(const Vector3& pm, bool anchored, double dt) noexcept {
  if (!master_filter_.has_motion_model()) {
    return;
  }
  if (anchored) {
    master_filter_.begin_smoothing();
    anchor_seed_ = pm;
    refine_left_s_ = kAnchorRefineS;
    return;
  }
  if (refine_left_s_ <= 0.0) {
    return;
  }
  // The anchor moves to the smoothed estimate of the voluntary master at the anchoring instant.
  // The feed-forward difference of a step uses one anchor, so the change enters through the PD
  // error and reaches the slave at the error pole (Kp/Kd), spread over the smoother's settling.
  anchor_.master_position =
      detail::refined_anchor(anchor_seed_, master_filter_.smoothed(), kAnchorRefineMaxM);
  refine_left_s_ -= dt;
  if (refine_left_s_ <= 0.0) {
    master_filter_.end_smoothing();
  }
}

void TeleopController::stop_anchor_refinement() noexcept {
  if (refine_left_s_ > 0.0) {
    master_filter_.end_smoothing();
    refine_left_s_ = 0.0;
  }
}

}  // namespace teleop::control
