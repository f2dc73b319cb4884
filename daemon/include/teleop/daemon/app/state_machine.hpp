#pragma once
// The daemon's state machine (docs/operation.md):
//
//   init -> configuring drives -> enabling -> ready <-> following
//                                   |          |  \        |
//                                   +--------> fault <-----+      (any fault; quick stop, hold)
//   fault --(explicit reset)--> ready (re-anchors on the next engagement)
//   any state --(SIGTERM/SIGINT)--> stopping -> stopped
//
// Engagement is edge-triggered: the clutch must go from released to engaged while the machine is
// ready and the master sample is valid. A clutch still held when the machine returns to ready
// (after a fault reset) does not engage until it is released and pressed again, so the slave never
// starts following on its own. Pure logic, real-time safe (no allocation, no lock).
#include <cstdint>

#include "teleop/daemon/app/press_latch.hpp"
#include "teleop/daemon/exchange/fault_reason.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"

namespace teleop::daemon {

/// What happened in one update (for logging and for the loop's actions).
struct Transition {
  bool changed{false};                     ///< the state changed
  DaemonState from{DaemonState::kInit};    ///< previous state
  DaemonState to{DaemonState::kInit};      ///< new state
  FaultReason reason{FaultReason::kNone};  ///< why (faults, refusals)
  bool refused_engage{false};              ///< an engagement edge was refused (see reason)
};

/// The state machine.
class StateMachine {
 public:
  /// Current state.
  [[nodiscard]] DaemonState state() const noexcept { return state_; }
  /// Reason of the last fault (kNone when none since the last reset).
  [[nodiscard]] FaultReason fault_reason() const noexcept { return fault_reason_; }
  /// True when the slave follows the master (state following).
  [[nodiscard]] bool following() const noexcept { return state_ == DaemonState::kFollowing; }
  /// True when the drives are enabled and commanded (ready, following).
  [[nodiscard]] bool operational() const noexcept {
    return state_ == DaemonState::kReady || state_ == DaemonState::kFollowing;
  }

  /// init -> configuring drives.
  Transition begin_configuring() noexcept;
  /// configuring drives -> enabling.
  Transition begin_enabling() noexcept;
  /// enabling -> ready.
  Transition drives_enabled() noexcept;

  /// One cycle's clutch input: `clutch` is the requested engagement level (button or remote),
  /// `master_valid` tells whether the current master sample may be followed. Engages on a rising
  /// edge in ready with a valid master; disengages (following -> ready) when the clutch is
  /// released.
  Transition update_clutch(bool clutch, bool master_valid) noexcept;

  /// Any fault: ready/following/enabling/configuring -> fault with `reason`. In fault, stopping or
  /// stopped the call changes nothing (the first reason is kept).
  Transition fault(FaultReason reason) noexcept;

  /// Explicit reset: fault -> ready. Refused (changed = false) in any other state. The next
  /// engagement needs a fresh clutch edge and re-anchors.
  Transition reset_fault() noexcept;

  /// Any state -> stopping.
  Transition begin_stopping() noexcept;
  /// stopping -> stopped.
  Transition stopped() noexcept;

 private:
  Transition go(DaemonState to, FaultReason reason) noexcept;
  DaemonState state_{DaemonState::kInit};
  FaultReason fault_reason_{FaultReason::kNone};
  /// The clutch level of the previous update; latched: a clutch held across (re-)entering ready,
  /// or a refused press, must be released and pressed again.
  PressLatch clutch_;
};

}  // namespace teleop::daemon
