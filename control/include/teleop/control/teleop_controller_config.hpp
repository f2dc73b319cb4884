#pragma once
// The TeleopController's settings, laid out as the sections of teleopd.yaml they come from: every
// field is named as its key (`mapping.kp`, `slave.ik.damping_max_m`, `filters.master.cutoff_hz`,
// `safety.max_tip_speed_m_s`, `loop.rate_hz`), so each issue validate() reports is the key itself.
// The exceptions, values the daemon converts to the controller's unit, are marked "converted"
// (`mapping.registration` from `registration_rpy_deg`, the latency compensation's times from
// [ms]); the rest (max_dt_s, master_velocity_source, the joint limit overrides) is not in the file.
// Defaults are the paper's settings where it has one (the daemon's own defaults are its keys').
#include <optional>

#include "teleop/control/fixtures.hpp"
#include "teleop/control/latency_compensation.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Where the master velocity Xmdot of eq. (5)/(8) comes from.
enum class MasterVelocitySource {
  kFilteredDifference,  ///< difference of the filtered master position / dt
  kMasterJacobian,      ///< StepInput::master_velocity (master Jacobian, eq. 2); falls back to the
                        ///< difference when absent
};

/// Which slave pose Xs the PD law compares against.
enum class FeedbackSource {
  kCommanded,  ///< FK of the commanded joints (the paper's semantics)
  kMeasured,   ///< FK of the measured joints
};

/// How the inverse kinematics weighs the tool tip against the orientation.
enum class IkPriority {
  kTipFirst,  ///< translation first, orientation in its null space, limits inside (PriorityIk)
  kWeighted,  ///< one damped least-squares solve of both (orientation rows weighted), limits after
};

/// `loop:` the cycle the controller runs in.
struct ControllerLoop {
  /// Control rate [Hz]: the nominal period is 1 / rate_hz ((Kp/Kd)·period must be < 2), and the
  /// filters' sample rate.
  double rate_hz{1000.0};
};

/// `filters:` the two filters (FilterConfig's fields are the keys of each).
struct ControllerFilters {
  FilterConfig master{};  ///< on the master tip position (paper: moving average, n = 15)
  FilterConfig slave{};   ///< on the joint command sent to the slave
};

/// `mapping:` master -> slave (eq. 4-9 and the orientation).
struct ControllerMapping {
  /// Scale k per slave-base axis (eq. 4, 9): slave displacement = master displacement / k; > 0.
  Vector3 k{Vector3::Ones()};
  /// Registration rotation R_ms: master frame -> slave base frame (proper rotation matrix);
  /// converted from `registration_rpy_deg`.
  Matrix3 registration{Matrix3::Identity()};
  double kp{0.3};    ///< proportional gain Kp of eq. (6)/(8) (paper: 0.3); the pole is Kp/Kd
  double kd{0.001};  ///< derivative gain Kd of eq. (6)/(8); Kp/Kd is the error pole [1/s]
  double orientation_gain_per_s{300.0};  ///< PD pole of the orientation error (log map) [1/s]
  bool lock_translation{false};          ///< slave holds its anchor position
  bool lock_orientation{false};          ///< slave holds its anchor orientation
  /// Servo latency compensation (latency_compensation.hpp; its times converted from [ms]);
  /// latency_s 0 = off.
  LatencyCompensationConfig latency_compensation{};
};

/// `slave.workspace:` the box the slave tip is kept in, base frame.
struct ControllerWorkspace {
  Vector3 min_m{Vector3::Constant(-2.0)};  ///< lower corner [m]
  Vector3 max_m{Vector3::Constant(2.0)};   ///< upper corner [m]
};

/// `slave.ik:` the inverse kinematics.
struct ControllerIk {
  double damping_max_m{0.05};             ///< DLS lambda_max [m]
  double manipulability_threshold{5e-3};  ///< w0 for |det J| [m^3]; below it damping rises
  /// Largest joint step per cycle [rad|m], > 0 (the file gives one for every joint).
  JointVector max_increment{JointVector::Constant(0.005)};
  IkPriority priority{IkPriority::kTipFirst};  ///< tip first (default) or weighted
  /// kTipFirst: a singular value of a task's Jacobian below this is damped [m/rad or rad/rad].
  double singular_value_threshold{0.02};
  /// kWeighted: weight of the orientation rows against the translation rows [m/rad].
  double orientation_weight{1.0};
};

/// `slave:` the arm's settings the controller uses (the kinematics are the chain).
struct ControllerSlave {
  FeedbackSource feedback{FeedbackSource::kCommanded};  ///< Xs for the PD law
  ControllerWorkspace workspace{};                      ///< tip box
  ControllerIk ik{};                                    ///< inverse kinematics
};

/// `safety:` the controller's limit.
struct ControllerSafety {
  /// Commanded tip speed limit [m/s]: a step whose tip moves more than this * dt is scaled down
  /// uniformly in joint space (TipSpeedLimiter); 0 = no limit.
  double max_tip_speed_m_s{0.0};
};

/// Every tunable of the controller.
struct TeleopControllerConfig {
  ControllerLoop loop{};        ///< `loop:`
  ControllerFilters filters{};  ///< `filters:`
  ControllerMapping mapping{};  ///< `mapping:`
  ControllerSlave slave{};      ///< `slave:`
  ControllerSafety safety{};    ///< `safety:`
  /// `fixtures:` the virtual fixtures at construction (fixtures.hpp; validated against the
  /// workspace box); set_fixtures() replaces them.
  FixtureConfig fixtures{};
  double max_dt_s{0.05};  ///< a step with dt above this is rejected (held) [s]
  MasterVelocitySource master_velocity_source{MasterVelocitySource::kFilteredDifference};
  /// Per-joint velocity limits [rad/s|m/s]; empty = the chain's values. Must be > 0 and not above
  /// the chain's.
  std::optional<JointVector> velocity_limits{};
  /// Lower position limits [rad|m]; empty = the chain's. Must lie within the chain's limits.
  std::optional<JointVector> position_min{};
  /// Upper position limits [rad|m]; empty = the chain's. Must lie within the chain's limits.
  std::optional<JointVector> position_max{};

  /// The design control period [s]: 1 / loop.rate_hz.
  [[nodiscard]] double nominal_period_s() const noexcept { return 1.0 / loop.rate_hz; }
};

}  // namespace teleop::control
