// TeleopController::step(): master filter -> mapping (eq. 4-9 + orientation) -> DLS IK (eq. 3) ->
// limits -> slave filter. noexcept and allocation-free.
#include "teleop/control/teleop_controller.hpp"

#include <algorithm>
#include <cmath>

#include "so3.hpp"

namespace teleop::control {

namespace {

Pose to_pose(const Isometry3& t) noexcept {
  Pose p;
  p.position = t.translation();
  p.orientation = Quaternion(t.linear());
  p.orientation.normalize();
  return p;
}

/// Clips the translation `dp` [m] from `p` so the tip never moves further out of the box; inward
/// motion is always allowed. Returns true if anything was clipped.
bool clip_to_box(const Vector3& p, const Vector3& lo, const Vector3& hi, Vector3& dp) noexcept {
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

}  // namespace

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
  config_.scale = scale;
  need_anchor_ = true;
  return true;
}

bool TeleopController::input_valid(const StepInput& in) const noexcept {
  if (!in.master_position.allFinite() || !in.measured_joints.allFinite()) {
    return false;
  }
  if (!in.master_orientation.coeffs().allFinite()) {
    return false;
  }
  const double qn = in.master_orientation.norm();
  if (!(qn > 0.5 && qn < 1.5)) {
    return false;
  }
  if (in.has_master_velocity && !in.master_velocity.allFinite()) {
    return false;
  }
  return std::isfinite(in.dt_s) && in.dt_s > 0.0 && in.dt_s <= config_.max_dt_s;
}

void TeleopController::take_anchor(const Vector3& master_position, const Matrix3& master_rotation,
                                   const Isometry3& slave_pose) noexcept {
  anchor_.master_position = master_position;
  anchor_.master_rotation = master_rotation;
  anchor_.slave_position = slave_pose.translation();
  anchor_.slave_rotation = slave_pose.linear();
  anchor_.rotation_tail =
      master_rotation.transpose() * config_.registration.transpose() * anchor_.slave_rotation;
  prev_master_filtered_ = master_position;
  prev_master_predicted_ = master_position;
  prev_desired_rotation_ = anchor_.slave_rotation;
  need_anchor_ = false;
}

const TeleopController::Kinematics& TeleopController::kinematics_at(const JointVector& q) noexcept {
  if (!(q.array() == kinematics_.q.array()).all()) {  // NaN never compares equal: recomputed
    kinematics_.q = q;
    chain_.forward_and_jacobian(q, kinematics_.pose, kinematics_.jacobian);
  }
  return kinematics_;
}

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
  out.manipulability = std::abs(kin.jacobian.determinant());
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
  Vector3 d = master_filter_.smoothed() - anchor_seed_;
  const double n = d.norm();
  if (!std::isfinite(n)) {
    d.setZero();
  } else if (n > kAnchorRefineMaxM) {
    d *= kAnchorRefineMaxM / n;
  }
  anchor_.master_position = anchor_seed_ + d;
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

StepOutput TeleopController::step(const StepInput& in) noexcept {
  if (!input_valid(in)) {
    return hold(true);
  }
  const double dt = in.dt_s;

  // Master filter (runs whether or not the clutch is engaged, so it is settled at engagement).
  const Vector3 pm = filter_master(in.master_position, dt);
  const Matrix3 rm = in.master_orientation.normalized().toRotationMatrix();

  if (!in.engaged) {
    stop_anchor_refinement();
    engaged_ = false;
    prev_master_filtered_ = pm;
    prev_master_predicted_ = pm;
    StepOutput held = hold(false);
    held.master_filtered = pm;
    return held;
  }

  StepOutput out;
  out.flags.engaged = true;
  out.master_filtered = pm;

  // The cache itself: x_cmd and jac are last used before the output's kinematics_at() below
  // refreshes it.
  const Kinematics& start = kinematics_at(q_int_);
  const Isometry3& x_cmd = start.pose;
  const Matrix6& jac = start.jacobian;
  const bool commanded_feedback = config_.feedback == FeedbackSource::kCommanded;
  const Isometry3 x_fb = commanded_feedback ? x_cmd : chain_.forward(in.measured_joints);

  if (need_anchor_ || !engaged_) {
    take_anchor(pm, rm, x_fb);
    predictor_.restart();
    out.flags.anchored = true;
  }
  refine_anchor(pm, out.flags.anchored, dt);
  engaged_ = true;

  const Matrix3& reg = config_.registration;
  const Vector3& k = config_.scale;

  // Latency compensation: the master predicted the servo latency ahead (zero at the anchoring
  // step, then ramped in; latency_compensation.hpp).
  Vector3 vel;
  Vector3 acc;
  master_motion(vel, acc);
  const Vector3 offset = out.flags.anchored ? Vector3::Zero() : predictor_.offset(vel, acc, dt);
  const Vector3 pp = pm + offset;

  // Translation, eq. (4)-(8), in slave-base axes; e is in master units [m of master motion].
  // Forward-Euler discretisation of eq. (8) over the period [t_{k-1}, t_k]: the PD term uses the
  // error at the start of the period, e_{k-1} = R (Xm_{k-1} - Xm0) - k (Xs - Xs0), and the
  // feed-forward carries the master's motion over the period. The error then obeys
  // e_k = (1 - Kp/Kd T) e_{k-1}. With latency compensation Xm is the predicted master: the
  // feed-forward and, with commanded feedback, the PD error use it; with measured feedback the PD
  // error compares the measured pose with the reference of its own instant (unpredicted).
  Vector3 dm = reg * (pm - anchor_.master_position);
  Vector3 dm_prev = reg * (prev_master_filtered_ - anchor_.master_position);
  Vector3 dp_ref = reg * (pp - anchor_.master_position);
  Vector3 dp_ref_prev = reg * (prev_master_predicted_ - anchor_.master_position);
  Vector3 dm_step = dp_ref - dp_ref_prev;
  if (config_.master_velocity_source == MasterVelocitySource::kMasterJacobian &&
      in.has_master_velocity) {
    dm_step = reg * (in.master_velocity * dt + (pp - pm) -
                     (prev_master_predicted_ - prev_master_filtered_));
  }
  if (out.flags.anchored) {
    dm_step.setZero();  // nothing moves at the anchoring instant, whatever the velocity source
  }
  if (config_.lock_translation) {
    dm.setZero();
    dm_prev.setZero();
    dp_ref.setZero();
    dp_ref_prev.setZero();
    dm_step.setZero();
  }
  // The same in slave units through the fixtures (fixtures.hpp): the reference the hand demands,
  // r, becomes S(r) = shape(r) + o, where o brings an anchor off a fixture onto it at the
  // capture speed. Where no fixture acts S(r) = r and this is eq. (8) unchanged:
  //   dp = S(r_k) - S(r_k-1) + Kp/Kd T (S(r_pd,k-1) - Xs).
  const Vector3& xs0 = anchor_.slave_position;
  const Vector3& pd_ref_prev = commanded_feedback ? dp_ref_prev : dm_prev;
  const Vector3 r_prev = xs0 + dp_ref_prev.cwiseQuotient(k);
  const Vector3 r_now = r_prev + dm_step.cwiseQuotient(k);
  if (out.flags.anchored) {
    capture_offset_ = x_fb.translation() - fixtures_.shape(x_fb.translation());
  }
  const Vector3 s_prev = shaped(r_prev);
  const Vector3 s_pd = shaped(xs0 + pd_ref_prev.cwiseQuotient(k));
  const double capture_step = fixtures_.config().axis.capture_speed_m_s * dt;
  const double offset_norm = capture_offset_.norm();
  capture_offset_ *= offset_norm > capture_step ? 1.0 - capture_step / offset_norm : 0.0;
  const Vector3 s_now_raw = fixtures_.shape(r_now);
  out.flags.fixture_limited = (s_now_raw - r_now).squaredNorm() > 1e-24;
  const Vector3 s_now = s_now_raw + capture_offset_;
  // Per-step gain Kp/Kd T, clamped to 1 (dead-beat) so that a long cycle cannot destabilise.
  const double pole_step = std::min(config_.kp / config_.kd * dt, 1.0);
  const Vector3 dp = s_now - s_prev + pole_step * (s_pd - x_fb.translation());
  prev_master_predicted_ = pp;

  // Orientation: R_des = R_ms (Rm Rm0^T) R_ms^T Rs0; error log(R_des,k-1 Rs^T) with its own
  // pole, feed-forward log(R_des,k R_des,k-1^T).
  Matrix3 r_des = anchor_.slave_rotation;
  if (!config_.lock_orientation) {
    r_des = (reg * rm) * anchor_.rotation_tail;  // = R_ms (Rm Rm0^T) R_ms^T Rs0
  }
  const Vector3 eo_prev = detail::log_so3(prev_desired_rotation_ * x_fb.linear().transpose());
  r_des = align_tool(r_des, out.flags.anchored, dt);
  const Vector3 dphi_ff = detail::log_so3(r_des * prev_desired_rotation_.transpose());
  const double orient_step = std::min(config_.orientation_gain * dt, 1.0);
  const Vector3 dphi = dphi_ff + orient_step * eo_prev;
  prev_desired_rotation_ = r_des;
  prev_master_filtered_ = pm;

  // Workspace box on the commanded tip.
  Vector3 dp_box = dp;
  out.flags.workspace_limited =
      clip_to_box(x_cmd.translation(), config_.workspace_min, config_.workspace_max, dp_box) ||
      (out.flags.fixture_limited && fixtures_.at_workspace_boundary(s_now_raw));
  Vector6 dx;
  dx << dp_box, dphi;
  if (out.flags.anchored) {
    dx.setZero();  // the anchoring step holds exactly (no rounding-level motion either)
  }

  // Inverse differential kinematics, eq. (3), and joint limits.
  JointVector dq;
  LimitFlags lf;
  if (config_.ik_priority == IkPriority::kTipFirst) {
    // Tip first, orientation in its null space, the limits inside the solver (priority_ik.hpp);
    // the limits after it only guard (they act on nothing the solver returns).
    const PriorityIkResult pr = priority_ik_.solve(jac, dx, step_bounds(limits_, q_int_, dt));
    dq = pr.dq;
    out.manipulability = pr.manipulability;
    out.flags.near_singular = out.manipulability < config_.manipulability_threshold;
    out.damping = pr.damped ? config_.ik_damping_max : 0.0;
    out.tip_outcome = pr.tip;
    out.orientation_outcome = pr.orientation;
    out.flags.tip_limited = pr.tip.limited;
    out.flags.orientation_limited = pr.orientation.limited;
    lf = apply_joint_limits(limits_, q_int_, dt, dq);
    for (const TaskOutcome* t : {&pr.tip, &pr.orientation}) {
      if (t->limited && t->limit_joint >= 0) {
        const int j = t->limit_joint;
        if (t->limit_position) {
          lf.position = true;
        } else if (limits_.max_increment[j] < limits_.velocity_max[j] * dt) {
          lf.increment = true;
        } else {
          lf.velocity = true;
        }
      }
    }
  } else {
    // Weighted: one damped least-squares solve of [J1; w J2] dq = [dp; w dphi], limits after.
    Matrix6 jw = jac;
    Vector6 dxw = dx;
    jw.bottomRows<3>() *= config_.orientation_weight;
    dxw.tail<3>() *= config_.orientation_weight;
    const DlsResult ik = ik_.solve(jw, dxw);
    dq = ik.dq;
    out.manipulability = ik.manipulability;
    out.damping = ik.damping;
    out.flags.near_singular = ik.near_singular;
    lf = apply_joint_limits(limits_, q_int_, dt, dq);
  }
  out.flags.tip_speed_limited = tip_limiter_.limit(chain_, x_cmd.translation(), q_int_, dt, dq);
  const JointVector q_next = q_int_ + dq;
  if (!q_next.allFinite()) {
    StepOutput held = hold(true);
    held.master_filtered = pm;
    return held;
  }
  q_int_ = q_next;

  // Slave-side filter, then the limits again against the previous output.
  JointVector q_new = q_int_;
  LimitFlags lf2;
  if (slave_filter_.kind() != FilterKind::kNone) {
    JointVector dq_out = slave_filter_.filter(q_int_, dt) - q_out_;
    lf2 = apply_joint_limits(limits_, q_out_, dt, dq_out);
    if (tip_limiter_.max_speed_m_s() > 0.0) {
      out.flags.tip_speed_limited =
          tip_limiter_.limit(chain_, chain_.forward(q_out_).translation(), q_out_, dt, dq_out) ||
          out.flags.tip_speed_limited;
    }
    q_new = q_out_ + dq_out;
  }
  out.flags.fixture_guarded = guard_fixtures(q_new);
  out.increment = q_new - q_out_;
  q_out_ = q_new;

  out.joint_command = q_out_;
  const Isometry3 x_out = kinematics_at(q_out_).pose;
  tip_out_ = x_out.translation();
  out.commanded_pose = to_pose(x_out);
  // Errors now (after this step): against the new command, or the measured pose this cycle.
  const Isometry3& x_now = commanded_feedback ? x_out : x_fb;
  const Vector3& e_ref = commanded_feedback ? dp_ref : dm;
  const Vector3 e_slave = shaped(xs0 + e_ref.cwiseQuotient(k)) - x_now.translation();
  out.error_master = k.cwiseProduct(e_slave);
  out.error_slave << e_slave, detail::log_so3(r_des * x_now.linear().transpose());
  out.reference_position = shaped(xs0 + dm.cwiseQuotient(k));
  out.predicted_reference_position = xs0 + dp_ref.cwiseQuotient(k);
  out.shaped_reference_position = shaped(out.predicted_reference_position);
  out.prediction_horizon_s = out.flags.anchored ? 0.0 : predictor_.horizon_s();
  const Vector3 dm_raw = config_.lock_translation
                             ? Vector3::Zero()
                             : Vector3(reg * (in.master_position - anchor_.master_position));
  out.hand_reference_position = shaped(xs0 + dm_raw.cwiseQuotient(k));
  out.flags.velocity_limited = lf.velocity || lf2.velocity;
  out.flags.increment_limited = lf.increment || lf2.increment;
  out.flags.position_limited = lf.position || lf2.position;
  return out;
}

}  // namespace teleop::control
