#pragma once
// How teleopd reacts to signals (docs/operation.md, "Signals"): every asynchronous signal whose
// default action would end the process is a clean stop (the handler only records the signal and
// sets the stop flag) or is ignored.
#include <atomic>

namespace spdlog {
class logger;
}

namespace teleop::daemon {

/// The flag the signal handlers set; pass it to TeleopApp::run().
[[nodiscard]] std::atomic<bool>& stop_flag() noexcept;

/// Installs the handlers (clean stop: SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2; abnormal
/// clean stop: SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU, SIGIO, SIGPWR, SIGSTKFLT, SIGRTMIN..SIGRTMAX;
/// ignored: SIGPIPE, SIGXFSZ). Returns false if a sigaction() call failed (errno set).
[[nodiscard]] bool install_signal_handlers();

/// Logs which signal stopped the loop ("stopping on SIGHUP") and returns the exit code it implies:
/// 0 for none or a stop request, 1 for an abnormal signal.
[[nodiscard]] int report_stop_signal(spdlog::logger& logger);

}  // namespace teleop::daemon
