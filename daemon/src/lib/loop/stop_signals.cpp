// Signal handling of teleopd (docs/operation.md, "Signals").
#include "teleop/daemon/loop/stop_signals.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cstdint>

namespace teleop::daemon {
namespace {

std::atomic<bool> g_stop{false};
/// The first signal that asked for the stop (0: none); the handler only stores it.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the signal handler may only touch lock-free atomics");

extern "C" void on_signal(int sig) {
  int none = 0;
  (void)g_stop_signal.compare_exchange_strong(none, sig, std::memory_order_acq_rel);
  g_stop.store(true, std::memory_order_release);
}

/// What a signal does to the daemon (docs/operation.md, "Signals").
enum class SignalAction : std::uint8_t {
  kStop,          ///< clean stop (quick stop, stopping, drives disabled, summary), exit 0
  kAbnormalStop,  ///< the same clean stop, logged as an error, exit 1 (systemd restarts)
  kIgnore,        ///< ignored: the failing write returns an error instead
};

struct SignalEntry {
  int sig;
  const char* name;
  SignalAction action;
};

/// Every asynchronous signal whose default action ends the process. The synchronous ones (SIGSEGV,
/// SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS) keep their default: the process cannot go
/// on, and the drives quick-stop when the master heartbeat stops (can.drive_master_timeout_ms).
constexpr std::array<SignalEntry, 15> kSignals{{
    {SIGTERM, "SIGTERM", SignalAction::kStop},
    {SIGINT, "SIGINT", SignalAction::kStop},
    {SIGHUP, "SIGHUP", SignalAction::kStop},  // no reload: a new configuration needs a restart
    {SIGQUIT, "SIGQUIT", SignalAction::kStop},
    {SIGUSR1, "SIGUSR1", SignalAction::kStop},
    {SIGUSR2, "SIGUSR2", SignalAction::kStop},
    {SIGALRM, "SIGALRM", SignalAction::kAbnormalStop},  // teleopd arms no interval timer
    {SIGVTALRM, "SIGVTALRM", SignalAction::kAbnormalStop},
    {SIGPROF, "SIGPROF", SignalAction::kAbnormalStop},
    {SIGXCPU, "SIGXCPU", SignalAction::kAbnormalStop},  // RLIMIT_CPU / RLIMIT_RTTIME soft limit
    {SIGIO, "SIGIO", SignalAction::kAbnormalStop},
    {SIGPWR, "SIGPWR", SignalAction::kAbnormalStop},
    {SIGSTKFLT, "SIGSTKFLT", SignalAction::kAbnormalStop},
    {SIGPIPE, "SIGPIPE", SignalAction::kIgnore},  // a closed socket or pipe: EPIPE
    {SIGXFSZ, "SIGXFSZ", SignalAction::kIgnore},  // a recording past RLIMIT_FSIZE: EFBIG
}};

}  // namespace

std::atomic<bool>& stop_flag() noexcept {
  return g_stop;
}

/// Installs the handlers of kSignals and of SIGRTMIN..SIGRTMAX (abnormal stop). The handler only
/// stores the signal and sets the stop flag (async-signal-safe); every handled signal is blocked
/// while it runs.
bool install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (const SignalEntry& e : kSignals) {
    if (e.action != SignalAction::kIgnore) {
      sigaddset(&sa.sa_mask, e.sig);
    }
  }
  for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) {
    sigaddset(&sa.sa_mask, sig);
  }
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  for (const SignalEntry& e : kSignals) {
    if (sigaction(e.sig, e.action == SignalAction::kIgnore ? &ignore : &sa, nullptr) != 0) {
      return false;
    }
  }
  for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig) {
    if (sigaction(sig, &sa, nullptr) != 0) {
      return false;
    }
  }
  return true;
}

/// Logs which signal stopped the loop ("stopping on SIGHUP"); returns the exit code it implies
/// (0: none or a stop request, 1: an abnormal signal).
int report_stop_signal(spdlog::logger& logger) {
  const int sig = g_stop_signal.load(std::memory_order_acquire);
  if (sig == 0) {
    return 0;
  }
  for (const SignalEntry& e : kSignals) {
    if (e.sig == sig && e.action == SignalAction::kStop) {
      logger.info("stopping on {}", e.name);
      return 0;
    }
    if (e.sig == sig) {
      logger.error("stopping on {} (unexpected signal): quick stop, disabling drives", e.name);
      return 1;
    }
  }
  logger.error("stopping on SIGRTMIN+{} (unexpected signal): quick stop, disabling drives",
               sig - SIGRTMIN);
  return 1;
}

}  // namespace teleop::daemon
