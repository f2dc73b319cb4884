#pragma once
// The master-slave controller: one step() per control cycle composing
//   master filter -> mapping (eq. 4-9 + orientation) -> DLS IK (eq. 3) -> limits -> slave filter.
// Construction may allocate and throws ParameterError naming the bad field; reset(),
// set_scale() and step() are noexcept and allocation-free. See docs/control.md.
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "teleop/control/chain_description.hpp"
#include "teleop/control/dls_ik.hpp"
#include "teleop/control/fixtures.hpp"
#include "teleop/control/joint_limits.hpp"
#include "teleop/control/latency_compensation.hpp"
#include "teleop/control/motion_tracker.hpp"
#include "teleop/control/priority_ik.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/teleop_controller_config.hpp"
#include "teleop/control/tip_speed_limiter.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Inputs of one cycle.
struct StepInput {
  Vector3 master_position{Vector3::Zero()};               ///< master tip position [m], master frame
  Quaternion master_orientation{Quaternion::Identity()};  ///< stylus orientation, master frame
  Vector3 master_velocity{Vector3::Zero()};  ///< master tip velocity [m/s], master frame (optional)
  bool has_master_velocity{false};           ///< master_velocity is valid
  bool engaged{false};                       ///< clutch engaged (mapping active)
  JointVector measured_joints{JointVector::Zero()};  ///< measured slave joints [rad|m]
  double dt_s{0.001};                                ///< time since the previous step [s]
};

/// What limited or changed a step.
struct StepFlags {
  bool engaged{false};              ///< mapping active this cycle
  bool anchored{false};             ///< anchors (Xm0, Xs0, orientations) were taken this cycle
  bool velocity_limited{false};     ///< step scaled by a joint velocity limit
  bool increment_limited{false};    ///< step scaled by the maximum increment per cycle
  bool position_limited{false};     ///< a joint was clamped at a position limit
  bool workspace_limited{false};    ///< the tip motion was clipped to the workspace box
  bool tip_speed_limited{false};    ///< step scaled by the commanded tip speed limit
  bool near_singular{false};        ///< manipulability below the threshold (damping active)
  bool tip_limited{false};          ///< a joint limit kept the tip from its demanded motion
  bool orientation_limited{false};  ///< a joint limit kept the orientation from its demand
  bool fixture_limited{false};      ///< a fixture changed the reference (fixtures.hpp)
  bool fixture_guarded{false};      ///< the hard fixture guard shortened or held the command
  bool input_invalid{false};        ///< a non-finite/invalid input was rejected
  bool held{false};                 ///< the command was held unchanged (disengaged or invalid)
  /// True if any limit acted.
  [[nodiscard]] bool limited() const noexcept {
    return velocity_limited || increment_limited || position_limited || workspace_limited ||
           tip_speed_limited || tip_limited || orientation_limited || fixture_guarded;
  }
};

/// Outputs of one cycle.
struct StepOutput {
  JointVector joint_command{JointVector::Zero()};  ///< new joint command [rad|m]
  JointVector increment{JointVector::Zero()};      ///< joint_command - previous command
  /// e of eq. (4) [m of master motion], slave-base axes: R_ms (Xm - Xm0) - k (Xs - Xs0).
  Vector3 error_master{Vector3::Zero()};
  /// Slave-space error: rows 0-2 position [m] (= e / k), rows 3-5 orientation log map [rad],
  /// base frame.
  Vector6 error_slave{Vector6::Zero()};
  Pose commanded_pose{};       ///< FK of joint_command (base frame)
  double manipulability{0.0};  ///< |det J| at the command [m^3]
  double damping{0.0};         ///< DLS lambda used (tip first: lambda_max when any was damped)
  StepFlags flags{};           ///< see StepFlags
  /// What limited the tip / the orientation this step (tip-first IK; limit_joint -1: nothing).
  TaskOutcome tip_outcome{};
  TaskOutcome orientation_outcome{};  ///< see tip_outcome
  /// The slave tip's reference from the filtered master, Xs0 + R (Xm - Xm0) / k (per axis),
  /// through the fixtures [m, base frame]: what the controller tracks (control accuracy). NaN
  /// when the step held (not engaged, or an invalid input): a held step has no reference.
  Vector3 reference_position{Vector3::Constant(std::numeric_limits<double>::quiet_NaN())};
  /// The same from the raw master sample, Xs0 + R (Xm,raw - Xm0) / k, through the fixtures [m,
  /// base frame]: what the hand did, scaled (filter lag and removed tremor show against it).
  /// NaN when the step held.
  Vector3 hand_reference_position{Vector3::Constant(std::numeric_limits<double>::quiet_NaN())};
  /// The reference the hand demands: Xs0 + R (Xm - Xm0) / k from the filtered master predicted
  /// the compensated latency ahead, before the fixtures (the haptic force compares the slave
  /// with it) [m, base frame]. NaN when the step held.
  Vector3 predicted_reference_position{Vector3::Constant(std::numeric_limits<double>::quiet_NaN())};
  /// The reference the command aims at: FixtureSet::shape() of predicted_reference_position plus
  /// the capture offset that brings an anchor off a fixture onto it (equal to it where no fixture
  /// acts) [m, base frame]. NaN when the step held.
  Vector3 shaped_reference_position{Vector3::Constant(std::numeric_limits<double>::quiet_NaN())};
  /// The prediction horizon in use this step [s] (0 when not engaged or no compensation).
  double prediction_horizon_s{0.0};
  /// The master position after the master (tremor) filter, as this step used it [m, master
  /// frame]; NaN when the step did not run the filter (input invalid).
  Vector3 master_filtered{Vector3::Constant(std::numeric_limits<double>::quiet_NaN())};
};

/// Every rule the TeleopController constructor enforces on `config` with `chain` (which must itself
/// be valid, see validate(const ChainDescription&)), in one pass; empty when it can be built.
/// Fields are the paths in TeleopControllerConfig, which are the keys of teleopd.yaml
/// ("mapping.kp", "mapping.k[1]", "filters.master.cutoff_hz").
std::vector<FieldIssue> validate(const ChainDescription& chain,
                                 const TeleopControllerConfig& config);

namespace detail {
struct MasterDisplacement;  // the stages' data (control/src/teleop_controller_*.hpp)
struct ShapedReference;
/// Results stage 5 keeps for a stylus that does not turn (its rotation the same bit for bit, as a
/// still hand's encoders give) and a locked orientation (teleop_controller_orientation.hpp).
struct RotationMemo {
  /// Rm and the anchor's tail T that `desired` was taken for (NaN: none).
  Matrix3 master{Matrix3::Constant(std::numeric_limits<double>::quiet_NaN())};
  Matrix3 tail{Matrix3::Constant(std::numeric_limits<double>::quiet_NaN())};  ///< see master
  Matrix3 desired{Matrix3::Identity()};  ///< R_des = (R_ms Rm) T
  /// A desired rotation R that did not change between two steps (NaN: none) ...
  Matrix3 still{Matrix3::Constant(std::numeric_limits<double>::quiet_NaN())};
  Vector3 feed_forward{Vector3::Zero()};  ///< ... and its feed-forward log(R R^T) [rad]
};
}  // namespace detail

/// Jacobian + PD master-slave controller with clutch (increment control).
class TeleopController {
 public:
  /// How long after anchoring the master anchor is refined by the tremor canceller's fixed-point
  /// smoother [s] (the filtered master at one instant carries that instant's filter error, which
  /// would otherwise stay in the slave's offset for the whole stroke).
  static constexpr double kAnchorRefineS = 0.5;
  /// The largest anchor refinement [m of master motion].
  static constexpr double kAnchorRefineMaxM = 0.5e-3;
  /// Builds from a chain and a configuration; throws ParameterError naming the bad field.
  TeleopController(const ChainDescription& chain, const TeleopControllerConfig& config);

  /// Sets the command to the measured joints (clamped into the position limits), disengaged; the
  /// next engaged step takes new anchors. Non-finite entries keep the previous command.
  void reset(const JointVector& measured) noexcept;

  /// Changes k (per axis, all > 0 and finite) and re-anchors at the next step; returns false and
  /// changes nothing if `scale` is invalid.
  bool set_scale(const Vector3& scale) noexcept;
  /// Same with one k for all three axes.
  bool set_scale(double k) noexcept { return set_scale(Vector3::Constant(k)); }

  /// Sets the servo latency to compensate [s] (e.g. the identified one), clamped to
  /// [0, mapping.latency_compensation.max_horizon_s]; the horizon slews to it. False if not finite.
  bool set_latency(double latency_s) noexcept { return predictor_.set_latency(latency_s); }
  /// The prediction horizon the compensation moves to [s].
  [[nodiscard]] double latency_target_s() const noexcept { return predictor_.target_s(); }

  /// Replaces the virtual fixtures; the next engaged step re-anchors. Real-time safe: the caller
  /// validates them (validate() of fixtures.hpp against the workspace box); false (nothing
  /// changed) for what FixtureSet::adopt() refuses.
  bool set_fixtures(const FixtureConfig& fixtures) noexcept;
  /// The fixtures in use (with the workspace box).
  [[nodiscard]] const FixtureSet& fixtures() const noexcept { return fixtures_; }

  /// One control cycle. noexcept, allocation-free; NaN/inf inputs are rejected (command held,
  /// flags.input_invalid set) and never reach the output.
  StepOutput step(const StepInput& in) noexcept;

  /// Current joint command [rad|m].
  [[nodiscard]] const JointVector& command() const noexcept { return q_out_; }
  /// Configuration in use (mapping.k reflects set_scale()).
  [[nodiscard]] const TeleopControllerConfig& config() const noexcept { return config_; }
  /// The chain in use.
  [[nodiscard]] const SerialChain& chain() const noexcept { return chain_; }
  /// Effective joint limits (config merged with the chain).
  [[nodiscard]] const JointLimits& limits() const noexcept { return limits_; }

 private:
  struct Anchor {
    Vector3 master_position{Vector3::Zero()};  ///< filtered Xm0, master frame [m]
    Matrix3 master_rotation{Matrix3::Identity()};
    Vector3 slave_position{Vector3::Zero()};  ///< Xs0, base frame [m]
    Matrix3 slave_rotation{Matrix3::Identity()};
    /// Rm0^T R_ms^T Rs0: the constant right-hand factor of R_des = R_ms Rm (Rm0^T R_ms^T Rs0).
    Matrix3 rotation_tail{Matrix3::Identity()};
  };

  /// Forward kinematics and Jacobian at `q`, kept for the next call: the pose computed for one
  /// step's output is the next step's starting pose (the same joints, bit for bit), so each step
  /// evaluates the chain once instead of twice.
  struct Kinematics {
    JointVector q{JointVector::Constant(std::numeric_limits<double>::quiet_NaN())};
    Isometry3 pose{Isometry3::Identity()};
    Matrix6 jacobian{Matrix6::Zero()};
    std::uint64_t evaluation{0};       ///< counts the evaluations (0: none yet)
    double held_manipulability{-1.0};  ///< |det J| as hold() took it (< 0: not yet, at this q)
  };
  const Kinematics& kinematics_at(const JointVector& q) noexcept;
  /// The forward kinematics of the measured joints `q` in `storage` (the kept ones if at `q`).
  const Isometry3& measured_pose(const JointVector& q, Isometry3& storage) const noexcept;
  /// Whether `in` is finite and valid; `orientation_norm` gets |master_orientation|.
  [[nodiscard]] bool input_valid(const StepInput& in, double& orientation_norm) const noexcept;
  StepOutput hold(bool invalid) noexcept;

  // The stages of step(), in order (docs/architecture.md, "Control and guard"); each lives in
  // control/src/teleop_controller_<stage>.cpp with its pure parts in the private header of the
  // same name.
  /// 1 Master filter: runs the master filter (and the motion tracker) on `pm` [m]; returns the
  /// filtered position.
  Vector3 filter_master(const Vector3& pm, double dt) noexcept;
  /// The voluntary velocity [m/s] and acceleration [m/s^2] of the filtered master.
  void master_motion(Vector3& v, Vector3& a) const noexcept;
  /// 2 Anchor: the clutch out (holds, the next engaged step re-anchors)...
  StepOutput disengage(const Vector3& pm) noexcept;
  /// ... and in: takes the anchors when needed (returns true then) and refines the master's.
  bool anchor(const Vector3& pm, const Matrix3& rm, const Isometry3& feedback, double dt) noexcept;
  void take_anchor(const Vector3& master_position, const Matrix3& master_rotation,
                   const Isometry3& slave_pose) noexcept;
  /// Starts or continues the anchor refinement (kAnchorRefineS) at an engaged step.
  void refine_anchor(const Vector3& pm, bool anchored, double dt) noexcept;
  /// Ends it (clutch out, hold).
  void stop_anchor_refinement() noexcept;
  /// 3 Translation reference: the latency prediction and the displacements of eq. (4).
  detail::MasterDisplacement translation_reference(const StepInput& in, const Vector3& pm,
                                                   bool anchored) noexcept;
  /// 4 Fixtures: the references of `d` through the fixtures; `feedback_tip` [m].
  detail::ShapedReference shape_reference(const detail::MasterDisplacement& d,
                                          const Vector3& feedback_tip, bool anchored,
                                          double dt) noexcept;
  /// `x` [m] through the fixtures, plus the capture offset (teleop_controller_fixtures.hpp).
  [[nodiscard]] inline Vector3 shaped(const Vector3& x) const noexcept;
  /// 5 Orientation: R_des into `r_des`; returns the rotation increment [rad].
  Vector3 orientation_increment(const Matrix3& rm, const Isometry3& feedback, bool anchored,
                                double dt, Matrix3& r_des) noexcept;
  /// The tool alignment of a constrain axis applied to `r_des`, slewed (align_rate_rad_s).
  Matrix3 align_tool(const Matrix3& r_des, bool anchored, double dt) noexcept;
  /// 6 IK with limits from `start` for the tip increment `dp` [m] and rotation `dphi` [rad]:
  /// integrates q_int_; false (nothing changed) when the result would not be finite.
  bool integrate(const Kinematics& start, const Vector3& dp, const Vector3& dphi,
                 const detail::ShapedReference& s, double dt, StepOutput& out,
                 LimitFlags& limits) noexcept;
  // 7 Slave filter: detail::filter_slave() (teleop_controller_slave.hpp).
  /// 8 The hard fixture check on the new output `q_new`: shortened toward q_out_ until the tip's
  /// move is admissible (FixtureSet::admissible). Returns true if it acted.
  bool guard_fixtures(JointVector& q_new) noexcept;
  /// 9 Outputs: commanded pose, errors (against `measured`, null with commanded feedback) and
  /// references into `out`.
  void report(const StepInput& in, const detail::MasterDisplacement& d, const Isometry3* measured,
              const Matrix3& r_des, StepOutput& out) noexcept;

  SerialChain chain_;
  TeleopControllerConfig config_;
  JointLimits limits_;
  DampedLeastSquares ik_;
  PriorityIk priority_ik_;
  TipSpeedLimiter tip_limiter_;
  VectorFilter<3> master_filter_;
  VectorFilter<kSlaveJoints> slave_filter_;
  MotionTracker<3> tracker_;  ///< voluntary motion when the master filter has no model of it
  ReferencePredictor predictor_;
  FixtureSet fixtures_;
  Vector3 capture_offset_{Vector3::Zero()};  ///< anchor minus its shaped reference, decaying [m]
  Matrix3 align_rotation_{Matrix3::Identity()};  ///< the tool alignment in use (slewed)
  Vector3 tip_out_{Vector3::Zero()};             ///< FK of q_out_ (the commanded tip) [m]

  JointVector q_int_{JointVector::Zero()};  ///< integrated command before the slave filter
  JointVector q_out_{JointVector::Zero()};  ///< command output (after the slave filter)
  Anchor anchor_{};
  Kinematics kinematics_{};  ///< the chain at the last joints evaluated (NaN joints: none yet)
  Vector3 prev_master_filtered_{Vector3::Zero()};   ///< for the filtered difference [m]
  Vector3 prev_master_predicted_{Vector3::Zero()};  ///< the previous predicted master [m]
  Matrix3 prev_desired_rotation_{Matrix3::Identity()};
  Vector3 anchor_seed_{Vector3::Zero()};  ///< the filtered master at the anchoring step [m]
  double refine_left_s_{0.0};             ///< time left to refine the anchor [s]
  bool engaged_{false};
  bool need_anchor_{true};
  bool filters_primed_{false};
  /// log(R_des Rs^T) of the last output with commanded feedback [rad], taken at
  /// kinematics_.evaluation orientation_error_evaluation_ (0: none): the next step's error at its
  /// start when it starts from that evaluation.
  Vector3 orientation_error_{Vector3::Zero()};
  std::uint64_t orientation_error_evaluation_{0};
  double pd_pole_per_s_{config_.mapping.kp / config_.mapping.kd};  ///< Kp/Kd of eq. (8) [1/s]
  detail::RotationMemo rotation_memo_{};  ///< stage 5's results for a still stylus
};

}  // namespace teleop::control
