// TeleopController and the virtual fixtures (fixtures.hpp, docs/fixtures.md): stage 4 of step(),
// the reference through the fixtures with the capture offset; within stage 5 the tool alignment of
// a constrain axis; stage 8, the hard guard on the joint command; and replacing the fixtures.
#include "teleop_controller_fixtures.hpp"

#include <Eigen/Geometry>
#include <algorithm>

#include "so3.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop_controller_translation.hpp"

namespace teleop::control {

namespace {
/// Bisection steps of the guard: the admissible fraction of a step to 2^-12.
constexpr int kGuardBisections = 12;
}  // namespace

detail::ShapedReference TeleopController::shape_reference(const detail::MasterDisplacement& d,
                                                          const Vector3& feedback_tip,
                                                          bool anchored, double dt) noexcept {
  const Vector3& xs0 = anchor_.slave_position;
  const Vector3& k = config_.mapping.k;
  const bool commanded_feedback = config_.slave.feedback == FeedbackSource::kCommanded;
  detail::ReferencePoints r;
  r.prev = detail::slave_point(xs0, d.predicted_prev, k);
  r.pd_is_prev = commanded_feedback;  // the PD error compares with the predicted reference
  if (!commanded_feedback) {
    r.pd = detail::slave_point(xs0, d.filtered_prev, k);
  }
  r.now = detail::slave_point(r.prev, d.step, k);
  return detail::shape_references(fixtures_, config_.slave.workspace.min_m,
                                  config_.slave.workspace.max_m, r,
                                  anchored ? &feedback_tip : nullptr,
                                  fixtures_.config().axis.capture_speed_m_s * dt, capture_offset_);
}

bool TeleopController::set_fixtures(const FixtureConfig& fixtures) noexcept {
  if (!fixtures_.adopt(fixtures)) {
    return false;
  }
  config_.fixtures = fixtures;
  need_anchor_ = true;
  return true;
}

Matrix3 TeleopController::align_tool(const Matrix3& r_des, bool anchored, double dt) noexcept {
  if (!fixtures_.aligns_tool()) {
    align_rotation_.setIdentity();
    return r_des;
  }
  if (anchored) {
    align_rotation_.setIdentity();  // the anchoring step holds; the alignment slews from here
  }
  const Matrix3 target = fixtures_.aligned(r_des) * r_des.transpose();
  const Vector3 delta = detail::log_so3(align_rotation_.transpose() * target);
  const double angle = delta.norm();
  const double max_step = fixtures_.config().axis.align_rate_rad_s * dt;
  if (!(angle > max_step)) {
    align_rotation_ = target;
  } else {
    align_rotation_ =
        align_rotation_ * Eigen::AngleAxisd(max_step, delta / angle).toRotationMatrix();
  }
  return align_rotation_ * r_des;
}

bool TeleopController::guard_fixtures(JointVector& q_new) noexcept {
  const Vector3& lo = config_.slave.workspace.min_m;
  const Vector3& hi = config_.slave.workspace.max_m;
  if (detail::admissible_fast(fixtures_, lo, hi, tip_out_,
                              kinematics_at(q_new).pose.translation())) {
    return false;
  }
  // The largest fraction of the step whose tip is admissible (the previous output is: it passed
  // this check, or a constraint at it can only improve).
  const JointVector dq = q_new - q_out_;
  double lo_fraction = 0.0;
  double hi_fraction = 1.0;
  for (int i = 0; i < kGuardBisections; ++i) {
    const double mid = 0.5 * (lo_fraction + hi_fraction);
    if (fixtures_.admissible(tip_out_, chain_.forward(q_out_ + mid * dq).translation())) {
      lo_fraction = mid;
    } else {
      hi_fraction = mid;
    }
  }
  q_new = q_out_ + lo_fraction * dq;
  q_int_ = q_new;  // the integrator and the slave filter restart from the guarded command
  slave_filter_.reset(q_new);
  return true;
}

}  // namespace teleop::control
