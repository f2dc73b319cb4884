// Stage 1 of TeleopController::step(), the master filter: the master tip position through the
// master (tremor) filter, and the voluntary motion latency compensation predicts from (the
// filter's own model, or a MotionTracker on the filtered master). It runs every valid step,
// engaged or not, so that it is settled at the engagement.
#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

Vector3 TeleopController::filter_master(const Vector3& pm, double dt) noexcept {
  if (!filters_primed_) {
    master_filter_.reset(pm);
    tracker_.reset(pm);
    prev_master_filtered_ = pm;
    prev_master_predicted_ = pm;
    filters_primed_ = true;
    return pm;
  }
  Vector3 out = master_filter_.filter(pm, dt);
  if (!master_filter_.has_motion_model()) {
    tracker_.update(out, dt);
  }
  return out;
}

void TeleopController::master_motion(Vector3& v, Vector3& a) const noexcept {
  if (master_filter_.has_motion_model()) {
    v = master_filter_.voluntary_velocity();
    a = master_filter_.voluntary_acceleration();
  } else {
    v = tracker_.velocity();
    a = tracker_.acceleration();
  }
}

}  // namespace teleop::control
