#pragma once
// Task-priority inverse differential kinematics with the joint limits inside the solver.
//
// Primary task: the translation of the tool point, J1 dq = dp (J1 = rows 0-2 of the geometric
// Jacobian [m/rad]); secondary: the orientation, J2 dq = dphi (rows 3-5 [rad/rad]), resolved in the
// primary's null space with the primary's achieved motion held exactly (Chiaverini 1997,
// singularity-robust task priority), so orientation can only use the freedom translation leaves
// and never changes the tip's motion.
//
// Joint limits are constraints of the solution, not a clamp after it: each step's increment must
// lie in a box [lower, upper] (position, velocity and per-cycle increment limits, step_bounds()).
// Each task is solved by the Saturation in the Null Space algorithm (Flacco, De Luca and Khatib
// 2012; 2015): a joint that would leave the box is fixed at its bound and the task re-solved with
// the other joints; the task is scaled down (direction kept) to its largest feasible fraction when
// the remaining joints cannot do it; of the feasible candidates the one with the smallest task
// error is kept. So saturating one joint re-distributes the motion to the others, and when even
// the primary task is infeasible the tip stops in the infeasible direction only.
//
// Pseudo-inverses are damped per singular value (numerical filtering, Maciejewski and Klein 1988):
// a singular value sigma below the threshold sigma0 is inverted as sigma / (sigma^2 + lambda^2),
// lambda^2 = lambda_max^2 (1 - (sigma / sigma0)^2), so the solution stays bounded through
// singularities while directions far from singular are solved exactly.
//
// noexcept and allocation-free (fixed-size Eigen only). Equations: docs/control.md.
#include <array>
#include <vector>

#include "teleop/control/joint_limits.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// The box an increment must stay in this step [rad|m]; lower <= 0 <= upper always.
struct JointStepBounds {
  JointVector lower{JointVector::Zero()};  ///< most negative increment per joint
  JointVector upper{JointVector::Zero()};  ///< most positive increment per joint
  /// The position limit (not the velocity or increment limit) sets the lower / upper bound.
  std::array<bool, kSlaveJoints> lower_is_position{};
  std::array<bool, kSlaveJoints> upper_is_position{};  ///< see lower_is_position
};

/// The box for a step of `dt_s` [s] from `q`: position, velocity and per-cycle increment limits.
/// A joint outside its position range may only move back towards it (or stay).
[[nodiscard]] JointStepBounds step_bounds(const JointLimits& limits, const JointVector& q,
                                          double dt_s) noexcept;

/// Parameters of the solver.
struct PriorityIkConfig {
  double damping_max{0.02};               ///< lambda_max of the filtered pseudo-inverses
  double singular_value_threshold{0.02};  ///< sigma0: damping starts below this singular value
};

/// The rules of `config` (fields "damping_max_m", "singular_value_threshold", as the `slave.ik`
/// keys); empty = ok.
std::vector<FieldIssue> validate(const PriorityIkConfig& config);

/// What one task got.
struct TaskOutcome {
  double scale{1.0};           ///< fraction of the task achieved by scaling (1: not scaled)
  double residual{0.0};        ///< |J dq - demand| [m] (tip) or [rad] (orientation)
  bool limited{false};         ///< a joint limit changed the task's solution
  int limit_joint{-1};         ///< the first joint that limited it (-1: none)
  bool limit_upper{false};     ///< that joint was at its upper (true) or lower bound
  bool limit_position{false};  ///< that bound is its position limit (else velocity / increment)
};

/// Result of one solve.
struct PriorityIkResult {
  JointVector dq{JointVector::Zero()};  ///< joint increment within the box [rad|m]
  TaskOutcome tip;                      ///< the primary task
  TaskOutcome orientation;              ///< the secondary task
  /// Smallest singular value of J1 [m/rad]; on the fast path (J^-1 dx inside the box) a lower
  /// bound of J's: 1 / |J^-1|_F.
  double min_singular_value{0.0};
  double manipulability{0.0};  ///< |det J| (from the solver's own LU factorisation)
  bool damped{false};          ///< a singular value below the threshold was damped
};

/// The solver (see the file comment).
class PriorityIk {
 public:
  /// Throws ParameterError naming the bad field.
  explicit PriorityIk(const PriorityIkConfig& config);

  /// Solves J dq = dx (dx = [dp [m]; dphi [rad]]) tip first within `bounds`.
  [[nodiscard]] PriorityIkResult solve(const Matrix6& jac, const Vector6& dx,
                                       const JointStepBounds& bounds) const noexcept;

  /// The primary task alone (no orientation demand): for comparison and tests.
  [[nodiscard]] PriorityIkResult solve_tip_only(const Matrix6& jac, const Vector3& dp,
                                                const JointStepBounds& bounds) const noexcept;

  /// The configuration.
  [[nodiscard]] const PriorityIkConfig& config() const noexcept { return config_; }

 private:
  PriorityIkConfig config_;
};

}  // namespace teleop::control
