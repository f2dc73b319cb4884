#include "teleop/daemon/app/state_machine.hpp"

#include "teleop/core/enum_names.hpp"

namespace teleop::daemon {

namespace {

constexpr teleop::EnumNames<FaultReason, 21> kFaultReasonNames{{
    {FaultReason::kNone, "none"},
    {FaultReason::kMasterStale, "master stale"},
    {FaultReason::kMasterInvalid, "master sample not finite"},
    {FaultReason::kMasterJump, "master jump"},
    {FaultReason::kMasterError, "master device error"},
    {FaultReason::kDriveFault, "drive fault"},
    {FaultReason::kFollowingError, "following error"},
    {FaultReason::kHeartbeatLost, "heartbeat lost"},
    {FaultReason::kFeedbackLost, "drive feedback lost"},
    {FaultReason::kBusOff, "bus-off"},
    {FaultReason::kBusError, "bus error"},
    {FaultReason::kOverrun, "loop overruns"},
    {FaultReason::kCommandInvalid, "invalid joint command"},
    {FaultReason::kJointError, "joint tracking error"},
    {FaultReason::kStartupFailed, "drive start-up failed"},
    {FaultReason::kOperatorRequest, "operator request"},
    {FaultReason::kMasterSpeed, "master too fast"},
    {FaultReason::kTrackingError, "cartesian tracking error"},
    {FaultReason::kLoopStall, "loop stalled"},
    {FaultReason::kMasterOrientationJump, "master orientation jump"},
    {FaultReason::kMasterAngularSpeed, "master turned too fast"},
}};

}  // namespace

std::string_view to_string(FaultReason reason) noexcept {
  return teleop::to_name(kFaultReasonNames, reason);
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
  clutch_.latch_if_held();  // a clutch held across entering ready must be released
  return go(DaemonState::kReady, FaultReason::kNone);
}

Transition StateMachine::update_clutch(bool clutch, bool master_valid) noexcept {
  const bool press = clutch_.update(clutch);  // a rising edge not latched out
  if (state_ == DaemonState::kFollowing && !clutch) {
    return go(DaemonState::kReady, FaultReason::kNone);
  }
  if (state_ == DaemonState::kReady && press) {
    if (!master_valid) {
      Transition t = go(state_, FaultReason::kMasterInvalid);
      t.refused_engage = true;
      clutch_.latch();  // a refused press must be released and pressed again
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
  clutch_.latch_if_held();  // a clutch held across entering ready must be released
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
