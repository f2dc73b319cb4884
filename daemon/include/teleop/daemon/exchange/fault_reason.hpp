#pragma once
// Why the daemon left normal operation (shown in the status and logged through the event ring).
#include <cstdint>
#include <string_view>

namespace teleop::daemon {

/// Reason for a fault (or for a refused engagement / a disengagement).
enum class FaultReason : std::uint8_t {
  kNone = 0,         ///< no fault
  kMasterStale,      ///< no fresh master sample for longer than master.stale_fault_ms
  kMasterInvalid,    ///< master sample not finite (NaN/inf)
  kMasterJump,       ///< master moved more than master.jump_threshold_m in one sample
  kMasterError,      ///< the master device reported an error
  kDriveFault,       ///< a drive reported fault / EMCY / left operation enabled
  kFollowingError,   ///< a drive reported a CSP following error
  kHeartbeatLost,    ///< a drive's heartbeat timed out (or its NMT state changed)
  kFeedbackLost,     ///< position TPDOs missing for can.tpdo_miss_limit SYNCs
  kBusOff,           ///< a CAN controller went bus-off
  kBusError,         ///< error passive / TX queue full / other bus errors
  kOverrun,          ///< loop.overrun_fault_after consecutive overruns
  kCommandInvalid,   ///< a joint command was not finite or outside the joint limits
  kJointError,       ///< |commanded - measured| beyond safety.max_joint_error_rad
  kStartupFailed,    ///< configuring or enabling the drives failed
  kOperatorRequest,  ///< asked for (control socket) — not a fault
  kMasterSpeed,      ///< master faster than safety.max_master_speed_m_s over the window
  kTrackingError,    ///< |reference - commanded or measured tip| beyond max_tracking_error_m
  kLoopStall,        ///< the loop was blind (wake-to-wake) longer than master.stale_fault_ms
  /// the stylus turned more than master.orientation_jump_rad (or the gap's allowance) in one sample
  kMasterOrientationJump,
  /// the stylus turned faster than safety.max_master_angular_speed_rad_s over the window
  kMasterAngularSpeed,
};

/// Short lower-case name ("master stale", "heartbeat lost", ...).
[[nodiscard]] std::string_view to_string(FaultReason reason) noexcept;

}  // namespace teleop::daemon
