#pragma once
// The command guard (cycle step 5): the one check every joint command passes before it may go
// to the drives — finite, within the joint position limits (one tolerance,
// control::kPositionLimitTolerance), close enough to the measured joints
// (safety.max_joint_error_rad) and, while following, a commanded tip close enough to the hand's
// reference (safety.max_tracking_error_m). A command that passes is clamped onto the limits
// exactly. RT-safe: no allocation, noexcept.
#include "teleop/control/joint_limits.hpp"
#include "teleop/core/types.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/exchange/fault_reason.hpp"

namespace teleop::daemon {

/// Status text of a tracking-error fault (the guard's, and the measured one's in the cycle).
inline constexpr const char* kTrackingErrorDetail = "cartesian tracking error beyond safety limit";

/// The guard's answer on one candidate command.
struct GuardVerdict {
  FaultReason fault{FaultReason::kNone};  ///< kNone = the command may be sent
  const char* detail{""};                 ///< the status text of the fault ("" if none)
  double tracking_error_m{0.0};           ///< |commanded tip - reference| [m] (kTrackingError)
  teleop::JointVector command{teleop::JointVector::Zero()};  ///< the command to send (if kNone)
};

/// Checks joint commands against the limits and the safety bounds.
class CommandGuard {
 public:
  /// `limits`: the controller's joint limits (the same the drives are configured with).
  CommandGuard(const control::JointLimits& limits, const SafetyConfig& safety) noexcept;

  /// Judges `candidate` against `measured` [rad|m]; `tracking_error_m` [m] is the commanded
  /// tip's distance from the reference, judged only while `following`. Checks in this order:
  /// finiteness and limits, joint error, tracking error.
  [[nodiscard]] GuardVerdict check(const teleop::JointVector& candidate,
                                   const teleop::JointVector& measured, double tracking_error_m,
                                   bool following) const noexcept;

  /// The tracking bound [m].
  [[nodiscard]] double max_tracking_error_m() const noexcept { return max_tracking_error_m_; }

 private:
  control::JointLimits limits_;
  double max_joint_error_;       ///< [rad|m]
  double max_tracking_error_m_;  ///< [m]
};

}  // namespace teleop::daemon
