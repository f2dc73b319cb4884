#include "teleop/hal/canopen/drive_fault.hpp"

namespace teleop::hal::canopen {

const char* fault_kind_name(FaultKind kind) noexcept {
  switch (kind) {
    case FaultKind::kTxQueueFull:
      return "CAN transmit queue full";
    case FaultKind::kSendFailed:
      return "CAN send failed";
    case FaultKind::kMissedTpdo:
      return "missed position feedback (TPDO)";
    case FaultKind::kHeartbeatTimeout:
      return "heartbeat timeout";
    case FaultKind::kNodeStateChanged:
      return "drive NMT state changed";
    case FaultKind::kEmcy:
      return "emergency (EMCY)";
    case FaultKind::kDriveFault:
      return "drive in fault";
    case FaultKind::kLeftOperationEnabled:
      return "drive left operation enabled";
    case FaultKind::kFollowingError:
      return "following error";
    case FaultKind::kBusOff:
      return "bus-off";
    case FaultKind::kErrorPassive:
      return "error passive";
    case FaultKind::kBusError:
      return "CAN bus error";
    case FaultKind::kPdoLength:
      return "PDO length mismatch";
    case FaultKind::kInvalidCommand:
      return "non-finite joint target";
    case FaultKind::kCommandLimited:
      return "joint target outside limits (clamped)";
  }
  return "unknown fault";
}

}  // namespace teleop::hal::canopen
