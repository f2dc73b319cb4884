#pragma once
// Real-time set-up of the calling thread: SCHED_FIFO at a priority, CPU affinity, mlockall and a
// pre-faulted stack. Each step is attempted; what is not permitted is reported (the daemon warns
// and runs without it, unless loop.require_realtime is set, then it refuses to start).
#include <string>
#include <vector>

#include "teleop/daemon/config/config.hpp"

namespace teleop::daemon {

/// Outcome of apply_realtime().
struct RtSetupResult {
  bool sched_fifo{false};             ///< SCHED_FIFO at the priority is in effect
  bool affinity{false};               ///< pinned to loop.cpu (true when no CPU was asked for)
  bool memory_locked{false};          ///< mlockall succeeded (true when not asked for)
  bool stack_prefaulted{false};       ///< the stack was touched
  std::vector<std::string> warnings;  ///< one actionable line per step that failed
  /// True when every requested step succeeded.
  [[nodiscard]] bool complete() const noexcept {
    return sched_fifo && affinity && memory_locked && stack_prefaulted;
  }
};

/// Applies `loop` to the calling thread. Never throws; failures are in the result.
RtSetupResult apply_realtime(const LoopConfig& loop);

/// Normal scheduling (SCHED_OTHER, the static priority 0) for the calling thread, for blocking
/// non-real-time work on the loop thread. Returns 0 or the errno of pthread_setschedparam.
int use_normal_scheduling() noexcept;

/// SCHED_FIFO at `priority` (1..99) for the calling thread. Returns 0 or the errno (EPERM without
/// CAP_SYS_NICE or a LimitRTPRIO= at least `priority`).
int use_fifo_scheduling(int priority) noexcept;

/// Touches `kib` KiB of the calling thread's stack so later use does not page-fault.
void prefault_stack(int kib) noexcept;

}  // namespace teleop::daemon
