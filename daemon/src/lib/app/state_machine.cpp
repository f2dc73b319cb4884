#include "teleop/daemon/state_machine.hpp"

namespace teleop::daemon {

std::string_view to_string(FaultReason reason) noexcept {
  switch (reason) {
    case FaultReason::kNone:
      return "none";
    case FaultReason::kMasterStale:
      return "master stale";
    case FaultReason::kMasterInvalid:
      return "master sample not finite";
    case FaultReason::kMasterJump:
      return "master jump";
    case FaultReason::kMasterError:
      return "master device error";
    case FaultReason::kDriveFault:
      return "drive fault";
    case FaultReason::kFollowingError:
      return "following error";
    case FaultReason::kHeartbeatLost:
      return "heartbeat lost";
    case FaultReason::kFeedbackLost:
      return "drive feedback lost";
    case FaultReason::kBusOff:
      return "bus-off";
    case FaultReason::kBusError:
      return "bus error";
    case FaultReason::kOverrun:
      return "loop overruns";
    case FaultReason::kCommandInvalid:
      return "invalid joint command";
    case FaultReason::kJointError:
      return "joint tracking error";
    case FaultReason::kStartupFailed:
      return "drive start-up failed";
    case FaultReason::kOperatorRequest:
      return "operator request";
    case FaultReason::kMasterSpeed:
      return "master too fast";
    case FaultReason::kTrackingError:
      return "cartesian tracking error";
  }
  return "unknown";
}

Transition StateMachine::go(DaemonState to, FaultReason reason) noexcept {
  Transition t;
  t.from = state_;
  t.to = to;
  t.reason = reason;
  t.changed = to != state_;
  state_ = to;
  return t;
}

Transition StateMachine::begin_configuring() noexcept {
  if (state_ != DaemonState::kInit) {
    return go(state_, FaultReason::kNone);
  }
  return go(DaemonState::kConfiguringDrives, FaultReason::kNone);
}

Transition StateMachine::begin_enabling() noexcept {
  if (state_ != DaemonState::kConfiguringDrives) {
    return go(state_, FaultReason::kNone);
  }
  return go(DaemonState::kEnabling, FaultReason::kNone);
}

Transition StateMachine::drives_enabled() noexcept {
  if (state_ != DaemonState::kEnabling) {
    return go(state_, FaultReason::kNone);
  }
  need_release_ = clutch_prev_;
  return go(DaemonState::kReady, FaultReason::kNone);
}

Transition StateMachine::update_clutch(bool clutch, bool master_valid) noexcept {
  const bool rising = clutch && !clutch_prev_;
  clutch_prev_ = clutch;
  if (!clutch) {
    need_release_ = false;
  }
  if (state_ == DaemonState::kFollowing && !clutch) {
    return go(DaemonState::kReady, FaultReason::kNone);
  }
  if (state_ == DaemonState::kReady && rising && !need_release_) {
    if (!master_valid) {
      Transition t = go(state_, FaultReason::kMasterInvalid);
      t.refused_engage = true;
      need_release_ = true;  // a refused press must be released and pressed again
      return t;
    }
    return go(DaemonState::kFollowing, FaultReason::kNone);
  }
  return go(state_, FaultReason::kNone);
}

Transition StateMachine::fault(FaultReason reason) noexcept {
  switch (state_) {
    case DaemonState::kInit:
    case DaemonState::kConfiguringDrives:
    case DaemonState::kEnabling:
    case DaemonState::kReady:
    case DaemonState::kFollowing:
      fault_reason_ = reason;
      return go(DaemonState::kFault, reason);
    case DaemonState::kFault:
    case DaemonState::kStopping:
    case DaemonState::kStopped:
      break;
  }
  return go(state_, FaultReason::kNone);
}

Transition StateMachine::reset_fault() noexcept {
  if (state_ != DaemonState::kFault) {
    return go(state_, FaultReason::kNone);
  }
  fault_reason_ = FaultReason::kNone;
  need_release_ = clutch_prev_;
  return go(DaemonState::kReady, FaultReason::kOperatorRequest);
}

Transition StateMachine::begin_stopping() noexcept {
  if (state_ == DaemonState::kStopping || state_ == DaemonState::kStopped) {
    return go(state_, FaultReason::kNone);
  }
  return go(DaemonState::kStopping, FaultReason::kOperatorRequest);
}

Transition StateMachine::stopped() noexcept {
  return go(DaemonState::kStopped, FaultReason::kNone);
}

}  // namespace teleop::daemon
