#pragma once
// How the daemon answers a drive-layer fault (cycle step 3): the fault reason it enters (or none,
// for warnings the next cycle recovers from) and the event it logs. RT-safe, noexcept.
#include "teleop/daemon/exchange/event_queue.hpp"
#include "teleop/daemon/exchange/fault_reason.hpp"
#include "teleop/hal/canopen/drive_fault.hpp"

namespace teleop::daemon {

/// The daemon's reaction to a drive-layer fault: a fault reason, or kNone for warnings that the
/// next cycle recovers from (one refused frame: the next frame carries the full absolute target;
/// an EMCY 0x0000, error reset).
[[nodiscard]] FaultReason reason_of(const hal::canopen::DriveFault& f) noexcept;

/// The event a drive-layer fault is logged as.
[[nodiscard]] EventCode event_of(const hal::canopen::DriveFault& f) noexcept;

}  // namespace teleop::daemon
