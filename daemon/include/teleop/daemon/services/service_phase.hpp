#pragma once
// Service steps: the blocking, non-real-time work the loop thread does outside the cycle (start-up,
// fault reset, shutdown). Each step has a bound computed from the configured timeouts. While a step
// runs within its bound, the watchdog supervisor keeps petting systemd although the cycle counter
// stands still; a step that outlives its bound stops the petting, so a hung shutdown is still
// killed. docs/deployment.md relates these bounds to TimeoutStopSec= and WatchdogSec=.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>

#include "teleop/daemon/config/config.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::daemon {

/// One blocking service step.
enum class ServiceStep : std::uint8_t {
  kNone,        ///< no step: the loop cycles (or has not started)
  kStartUp,     ///< master start, drive boot-up, SDO configuration, enable
  kFaultReset,  ///< drive fault reset and re-enable (operator command)
  kQuickStop,   ///< shutdown: quick stop of every drive, waiting for quick stop active
  kDisable,     ///< shutdown: disable every drive, waiting for it to leave operation
  kMasterStop,  ///< shutdown: stop the master device
  kExit,        ///< after shutdown: summary, recorder and log flush before the process exits
};

/// Short name of a step ("quick stop", ...).
const char* to_string(ServiceStep step) noexcept;

/// Margin added to every step's configured timeout for the bound [ms] (polling, scheduling).
inline constexpr std::int64_t kServiceStepMarginMs = 500;

/// Longest time `step` may take with `cfg` [ms]: its configured timeouts plus the margin.
std::int64_t step_bound_ms(const DaemonConfig& cfg, ServiceStep step) noexcept;

/// Longest time the shutdown may take from `step` on (that step and every later one) [ms].
std::int64_t remaining_shutdown_bound_ms(const DaemonConfig& cfg, ServiceStep step) noexcept;

/// Worst-case shutdown (quick stop + disable + master stop + exit) [ms]; TimeoutStopSec= of the
/// unit should be at least this (teleopd sends EXTEND_TIMEOUT_USEC= when it is not).
inline std::int64_t shutdown_bound_ms(const DaemonConfig& cfg) noexcept {
  return remaining_shutdown_bound_ms(cfg, ServiceStep::kQuickStop);
}

/// STATUS= text of `step` for `drives` drives, naming what it waits for and its bound.
std::string step_status_text(ServiceStep step, int drives, std::int64_t bound_ms);

/// Told by TeleopApp when the loop thread leaves the cycle for a blocking step and when it returns
/// to the cycle. Called on the loop thread; implementations may block briefly and allocate.
class ServiceListener {
 public:
  virtual ~ServiceListener() = default;
  /// `step` begins now (a following step ends the previous one).
  virtual void begin_step(ServiceStep step) noexcept = 0;
  /// The service steps are over: the loop cycles next.
  virtual void end_steps() noexcept = 0;
};

/// The current step and its deadline, shared by the loop thread (writer) and the watchdog
/// supervisor (reader). Not real-time: begin() and text() take a mutex.
class ServiceProgress {
 public:
  /// Deadlines are on `clock` (must outlive this object).
  explicit ServiceProgress(const hal::Clock& clock) noexcept : clock_(clock) {}

  /// `step` begins now and should end within `bound_ms` [ms]; `text` is its status line.
  void begin(ServiceStep step, std::int64_t bound_ms, std::string text);
  /// No step runs any more (back to the cycle).
  void end() noexcept;
  /// The step now running (kNone between steps).
  [[nodiscard]] ServiceStep step() const noexcept { return step_.load(std::memory_order_acquire); }
  /// True while a step runs and its bound has not passed: the daemon is making progress.
  [[nodiscard]] bool within_bound() const noexcept;
  /// Steps begun so far.
  [[nodiscard]] std::uint64_t steps_begun() const noexcept {
    return steps_.load(std::memory_order_relaxed);
  }
  /// Status line of the running step ("" when none).
  [[nodiscard]] std::string text() const;

 private:
  const hal::Clock& clock_;
  std::atomic<ServiceStep> step_{ServiceStep::kNone};
  std::atomic<hal::TimeNs> deadline_ns_{0};
  std::atomic<std::uint64_t> steps_{0};
  mutable std::mutex mutex_;
  std::string text_;
};

/// True for the steps of the shutdown (quick stop, disable, master stop, exit).
[[nodiscard]] constexpr bool is_shutdown_step(ServiceStep step) noexcept {
  return step == ServiceStep::kQuickStop || step == ServiceStep::kDisable ||
         step == ServiceStep::kMasterStop || step == ServiceStep::kExit;
}

}  // namespace teleop::daemon
