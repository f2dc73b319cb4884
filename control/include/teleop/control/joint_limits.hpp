#pragma once
// Joint-space limits applied to every increment: velocity limits and the per-cycle maximum
// increment scale the whole step (direction kept), then position limits clamp each joint so that no
// joint is ever commanded past its limit.
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Per-joint limits (all vectors in joint units: [rad] or [m]).
struct JointLimits {
  JointVector position_min{JointVector::Constant(-3.14159)};  ///< [rad|m]
  JointVector position_max{JointVector::Constant(3.14159)};   ///< [rad|m]
  JointVector velocity_max{JointVector::Constant(1.0)};       ///< [rad/s|m/s], > 0
  JointVector max_increment{JointVector::Constant(0.01)};     ///< per cycle [rad|m], > 0
};

/// Which limits acted on a step.
struct LimitFlags {
  bool velocity{false};   ///< step scaled down by a velocity limit
  bool increment{false};  ///< step scaled down by the maximum increment
  bool position{false};   ///< a joint was clamped to a position limit
};

/// How far past a position limit a command may lie and still count as at the limit [rad|m]: the
/// rounding of q + dq when apply_joint_limits() stops a joint exactly at its limit. The one
/// tolerance of every position-limit check (the daemon's command guard); a command within it is
/// then clamped onto the limit exactly, so the drive layer's own clamp never acts on it.
inline constexpr double kPositionLimitTolerance = 1e-9;

/// True if every joint of `q` is finite and within the position limits, up to
/// kPositionLimitTolerance.
[[nodiscard]] bool within_position_limits(const JointLimits& limits, const JointVector& q) noexcept;

/// `q` with each joint clamped into [position_min, position_max].
[[nodiscard]] JointVector clamp_to_position_limits(const JointLimits& limits,
                                                   const JointVector& q) noexcept;

/// Limits `dq` (in place) for a step of `dt_s` [s] from `q`; q + dq is within the position limits
/// afterwards (if q was outside, the joint may only move back towards the range).
LimitFlags apply_joint_limits(const JointLimits& limits, const JointVector& q, double dt_s,
                              JointVector& dq) noexcept;

}  // namespace teleop::control
