#pragma once
// Watchdog supervisor: a non-real-time thread that pets the systemd watchdog (WATCHDOG=1) only
// while the daemon makes progress. The loop increments an atomic cycle counter every cycle; the
// supervisor looks at it every `check_period` and sends WATCHDOG=1 only if it advanced since the
// previous look, or while a service step (fault reset, shutdown; ServiceProgress) runs within its
// bound. A hung or frozen loop, or a step that outlives its bound, therefore stops the petting and
// systemd kills the service after WatchdogSec. systemd re-arms its watchdog on every WATCHDOG=1,
// also once the stop has begun, so the petting must go on through the whole shutdown: a single
// pet after SIGTERM followed by a silent shutdown longer than WatchdogSec ends in SIGABRT. The
// supervisor also forwards a status line to STATUS= when it changes (the step's own while one
// runs).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/daemon/services/systemd_notifier.hpp"

namespace teleop::daemon {

/// Counters of the supervisor (for tests and status).
struct WatchdogStats {
  std::uint64_t checks{0};          ///< times the counter was looked at
  std::uint64_t pets{0};            ///< WATCHDOG=1 sent
  std::uint64_t stalls{0};          ///< checks at which the counter had not advanced
  std::uint64_t status_updates{0};  ///< STATUS= sent
  std::uint64_t service_pets{0};    ///< pets while a service step ran (the counter stood still)
  std::uint64_t shutdown_pets{0};   ///< of these, pets during the shutdown steps
};

/// Pets the watchdog while `cycles` advances or a service step runs within its bound.
class WatchdogSupervisor {
 public:
  /// Returns the current status line (called on the supervisor thread; may allocate).
  using StatusProvider = std::function<std::string()>;

  /// `cycles` is the loop's cycle counter (must outlive the supervisor). `check_period` defaults
  /// to half the systemd watchdog interval (or 500 ms when the watchdog is off); `status` may be
  /// empty.
  WatchdogSupervisor(const SystemdNotifier& notifier, const std::atomic<std::uint64_t>& cycles,
                     StatusProvider status = {},
                     std::chrono::milliseconds check_period = std::chrono::milliseconds{0});
  /// Stops the thread.
  ~WatchdogSupervisor();
  WatchdogSupervisor(const WatchdogSupervisor&) = delete;
  WatchdogSupervisor& operator=(const WatchdogSupervisor&) = delete;

  /// Also pets while `progress` reports a step within its bound (nullptr = cycles only). Call
  /// before start(); `progress` must outlive the supervisor.
  void set_service_progress(const ServiceProgress* progress) noexcept { progress_ = progress; }
  /// SCHED_FIFO `priority` (1..99) for the supervisor thread, e.g. one above the loop: a loop
  /// that overruns every cycle never sleeps and would starve a supervisor below it, which then
  /// looks like a hang to systemd (the supervisor still pets only on progress). 0 (default): the
  /// thread keeps the scheduling it inherits. Call before start().
  void set_fifo_priority(int priority) noexcept { fifo_priority_ = priority; }
  /// Starts the thread.
  void start();
  /// Stops and joins the thread (idempotent).
  void stop();
  /// One supervision step (what the thread does each period); public for tests.
  void check_once();
  /// The period between checks.
  [[nodiscard]] std::chrono::milliseconds check_period() const noexcept { return period_; }
  /// Counters.
  [[nodiscard]] WatchdogStats stats() const noexcept;

 private:
  void run();

  const SystemdNotifier& notifier_;
  const std::atomic<std::uint64_t>& cycles_;
  StatusProvider status_;
  const ServiceProgress* progress_{nullptr};
  std::chrono::milliseconds period_;
  int fifo_priority_{0};
  std::uint64_t last_cycles_{0};
  bool first_check_{true};
  std::string last_status_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_requested_{false};
  std::atomic<std::uint64_t> checks_{0};
  std::atomic<std::uint64_t> pets_{0};
  std::atomic<std::uint64_t> stalls_{0};
  std::atomic<std::uint64_t> status_updates_{0};
  std::atomic<std::uint64_t> service_pets_{0};
  std::atomic<std::uint64_t> shutdown_pets_{0};
};

}  // namespace teleop::daemon
