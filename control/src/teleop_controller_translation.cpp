// Stage 3 of TeleopController::step(), the translation reference (teleop_controller_translation.hpp):
// the latency-compensated master and its displacements from the anchor, eq. (4)-(8).
#include "teleop_controller_translation.hpp"

#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

namespace detail {

MasterDisplacement master_displacement(const Matrix3& registration,
                                       const MasterSamples& s) noexcept {
  // Forward-Euler discretisation of eq. (8) over the period [t_k-1, t_k]: the PD term uses the
  // error at the start of the period, e_k-1 = R (Xm,k-1 - Xm0) - k (Xs - Xs0), and the
  // feed-forward carries the master's motion over the period. With latency compensation Xm is
  // the predicted master: the feed-forward and, with commanded feedback, the PD error use it;
  // with measured feedback the PD error compares the measured pose with the reference of its own
  // instant (unpredicted).
  const Matrix3& reg = registration;
  MasterDisplacement d;
  d.filtered = reg * (s.filtered - s.anchor);
  d.filtered_prev = reg * (s.filtered_prev - s.anchor);
  d.predicted = reg * (s.predicted - s.anchor);
  d.predicted_prev = reg * (s.predicted_prev - s.anchor);
  d.step = d.predicted - d.predicted_prev;
  if (s.velocity != nullptr) {
    d.step = reg * (*s.velocity * s.dt_s + (s.predicted - s.filtered) -
                    (s.predicted_prev - s.filtered_prev));
  }
  if (s.anchored) {
    d.step.setZero();  // nothing moves at the anchoring instant, whatever the velocity source
  }
  if (s.lock_translation) {
    d.filtered.setZero();
    d.filtered_prev.setZero();
    d.predicted.setZero();
    d.predicted_prev.setZero();
    d.step.setZero();
  }
  return d;
}

}  // namespace detail

void TeleopController::translation_reference(const StepInput& in, const Vector3& pm,
                                             bool anchored, detail::MasterDisplacement& d) noexcept {
  const double dt = in.dt_s;
  // Latency compensation: the master predicted the servo latency ahead (zero at the anchoring
  // step, then ramped in; latency_compensation.hpp).
  Vector3 vel;
  Vector3 acc;
  master_motion(vel, acc);
  const Vector3 offset = anchored ? Vector3::Zero() : predictor_.offset(vel, acc, dt);
  detail::MasterSamples s;
  s.anchor = anchor_.master_position;
  s.filtered = pm;
  s.predicted = pm + offset;
  s.filtered_prev = prev_master_filtered_;
  s.predicted_prev = prev_master_predicted_;
  const bool jacobian_velocity =
      config_.master_velocity_source == MasterVelocitySource::kMasterJacobian &&
      in.has_master_velocity;
  s.velocity = jacobian_velocity ? &in.master_velocity : nullptr;
  s.dt_s = dt;
  s.anchored = anchored;
  s.lock_translation = config_.lock_translation;
  d = detail::master_displacement(config_.registration, s);
  prev_master_filtered_ = s.filtered;
  prev_master_predicted_ = s.predicted;
}

}  // namespace teleop::control
