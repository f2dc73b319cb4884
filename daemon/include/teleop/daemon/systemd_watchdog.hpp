#pragma once
// Watchdog supervisor: a non-real-time thread that pets the systemd watchdog (WATCHDOG=1) only
// while the loop makes progress. The loop increments an atomic cycle counter every cycle; the
// supervisor looks at it every `check_period` and sends WATCHDOG=1 only if it advanced since the
// previous look. A hung or frozen loop therefore stops the petting and systemd restarts the service
// after WatchdogSec. The supervisor also forwards a status line to STATUS= when it changes.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "teleop/daemon/systemd_notifier.hpp"

namespace teleop::daemon {

/// Counters of the supervisor (for tests and status).
struct WatchdogStats {
  std::uint64_t checks{0};          ///< times the counter was looked at
  std::uint64_t pets{0};            ///< WATCHDOG=1 sent
  std::uint64_t stalls{0};          ///< checks at which the counter had not advanced
  std::uint64_t status_updates{0};  ///< STATUS= sent
};

/// Pets the watchdog while `cycles` advances.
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
  std::chrono::milliseconds period_;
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
};

}  // namespace teleop::daemon
