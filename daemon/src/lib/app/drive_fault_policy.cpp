// The daemon's answer to each drive-layer fault kind: fault reason and event code.
#include "drive_fault_policy.hpp"

namespace teleop::daemon {

FaultReason reason_of(const hal::canopen::DriveFault& f) noexcept {
  using hal::canopen::FaultKind;
  switch (f.kind) {
    case FaultKind::kTxQueueFull:
    case FaultKind::kErrorPassive:
      return FaultReason::kNone;
    case FaultKind::kSendFailed:
    case FaultKind::kBusError:
      return FaultReason::kBusError;
    case FaultKind::kMissedTpdo:
      return FaultReason::kFeedbackLost;
    case FaultKind::kHeartbeatTimeout:
    case FaultKind::kNodeStateChanged:
      return FaultReason::kHeartbeatLost;
    case FaultKind::kEmcy:
      return f.code == 0 ? FaultReason::kNone : FaultReason::kDriveFault;  // 0x0000 = error reset
    case FaultKind::kDriveFault:
    case FaultKind::kLeftOperationEnabled:
    case FaultKind::kPdoLength:
      return FaultReason::kDriveFault;
    case FaultKind::kFollowingError:
      return FaultReason::kFollowingError;
    case FaultKind::kBusOff:
      return FaultReason::kBusOff;
    case FaultKind::kInvalidCommand:
    case FaultKind::kCommandLimited:
      return FaultReason::kCommandInvalid;
  }
  return FaultReason::kDriveFault;
}

EventCode event_of(const hal::canopen::DriveFault& f) noexcept {
  using hal::canopen::FaultKind;
  switch (f.kind) {
    case FaultKind::kHeartbeatTimeout:
    case FaultKind::kNodeStateChanged:
      return EventCode::kHeartbeatLost;
    case FaultKind::kEmcy:
      return EventCode::kDriveEmcy;
    case FaultKind::kBusOff:
      return EventCode::kBusOff;
    case FaultKind::kTxQueueFull:
    case FaultKind::kSendFailed:
    case FaultKind::kBusError:
    case FaultKind::kErrorPassive:
      return EventCode::kCanTxError;
    default:
      break;
  }
  return EventCode::kDriveFault;
}

}  // namespace teleop::daemon
