// The command guard: finiteness and limits (one tolerance), joint error, tracking error.
#include "teleop/daemon/app/command_guard.hpp"

namespace teleop::daemon {

CommandGuard::CommandGuard(const control::JointLimits& limits, const SafetyConfig& safety) noexcept
    : limits_(limits),
      max_joint_error_(safety.max_joint_error_rad),
      max_tracking_error_m_(safety.max_tracking_error_m) {}

GuardVerdict CommandGuard::check(const teleop::JointVector& candidate,
                                 const teleop::JointVector& measured, double tracking_error_m,
                                 bool following) const noexcept {
  GuardVerdict v;
  if (!control::within_position_limits(limits_, candidate)) {
    v.fault = FaultReason::kCommandInvalid;
    v.detail = "joint command not finite or past a limit";
  } else if (((candidate - measured).cwiseAbs().array() > max_joint_error_).any()) {
    v.fault = FaultReason::kJointError;
    v.detail = "joint tracking error beyond safety limit";
  } else if (following && tracking_error_m > max_tracking_error_m_) {
    v.fault = FaultReason::kTrackingError;
    v.detail = kTrackingErrorDetail;
    v.tracking_error_m = tracking_error_m;
  } else {
    v.command = control::clamp_to_position_limits(limits_, candidate);
  }
  return v;
}

}  // namespace teleop::daemon
