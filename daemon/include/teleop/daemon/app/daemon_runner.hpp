#pragma once
// teleopd's process wiring, shared by main() and the tests: the log service, the application, the
// recorder, the control socket, systemd readiness and watchdog, and the threads they run on.
//
// Threads (real time): the caller's thread waits; the loop thread runs the start-up, the cycle and
// the shutdown, SCHED_FIFO only for the cycle (ServiceSupervision drops to normal priority for
// every blocking service step); the logger; the watchdog supervisor; the control socket's server.
// With sim_time everything that matters runs on the caller's thread on a simulated clock, as fast
// as the machine allows, and the control socket is not opened.
#include <ostream>
#include <string>

#include "teleop/daemon/config/config.hpp"

namespace teleop::daemon {

/// What one run takes from the command line.
struct RunOptions {
  std::string record;      ///< telemetry CSV to record to (empty: recording.path when enabled)
  double duration_s{0.0};  ///< run time [s] after start-up; 0 = until a stop signal
  bool sim_time{false};    ///< simulated clock (needs duration_s > 0)
};

/// One run of the daemon on a validated configuration.
class DaemonRunner {
 public:
  /// `out` receives the run summary and the recording line, `err` the start-up errors.
  DaemonRunner(const DaemonConfig& cfg, RunOptions options, std::ostream& out, std::ostream& err);

  /// Starts, runs until the stop flag (stop_signals.hpp) is raised or the duration has passed,
  /// shuts down and prints the summary. Returns the process exit code: 0 after a clean stop or the
  /// run time, 1 when start-up or the real-time set-up failed, or the stop signal's code.
  int run();

 private:
  const DaemonConfig& cfg_;
  RunOptions options_;
  std::ostream& out_;
  std::ostream& err_;
};

}  // namespace teleop::daemon
