// Stage 3 of TeleopController::step(), the translation reference
// (teleop_controller_translation.hpp): the latency-compensated master and its displacements from
// the anchor, eq. (4)-(8).
#include "teleop_controller_translation.hpp"

#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

detail::MasterDisplacement TeleopController::translation_reference(const StepInput& in,
                                                                   const Vector3& pm,
                                                                   bool anchored) noexcept {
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
  s.lock_translation = config_.mapping.lock_translation;
  detail::MasterDisplacement d = detail::master_displacement(config_.mapping.registration, s);
  prev_master_filtered_ = s.filtered;
  prev_master_predicted_ = s.predicted;
  return d;
}

}  // namespace teleop::control
