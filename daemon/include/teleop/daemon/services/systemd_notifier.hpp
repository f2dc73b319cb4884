#pragma once
// sd_notify wrapper: READY=1, STATUS=, WATCHDOG=1, STOPPING=1, and the watchdog interval from
// WATCHDOG_USEC (sd_watchdog_enabled). Outside systemd (no NOTIFY_SOCKET) every call is a no-op
// that returns false. Not real-time: call it from a non-RT thread (WatchdogSupervisor does). Safe
// to call from several threads at once.
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace teleop::daemon {

/// Thin, stateless-ish notifier over libsystemd's sd_notify.
class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC/WATCHDOG_PID from the environment (left in place).
  SystemdNotifier() noexcept;

  /// True when NOTIFY_SOCKET is set (we run under systemd with Type=notify or NotifyAccess).
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  /// Watchdog interval WatchdogSec= asks for, when the watchdog is enabled for this process.
  [[nodiscard]] std::optional<std::chrono::microseconds> watchdog_interval() const noexcept {
    return watchdog_;
  }

  /// READY=1 plus STATUS=`status` (when not empty). Returns true when systemd was told.
  bool ready(std::string_view status = {}) const;
  /// STATUS=`status` (shown by `systemctl status`).
  bool status(std::string_view status) const;
  /// WATCHDOG=1. Call only when the loop has made progress (WatchdogSupervisor does).
  bool watchdog() const;
  /// STOPPING=1 plus STATUS=`status` (when not empty).
  bool stopping(std::string_view status = {}) const;
  /// Sends an arbitrary newline-separated assignment list, e.g. "RELOADING=1".
  bool send(std::string_view assignments) const;

  /// Error text of the last failed send ("" when none), e.g. "sd_notify: Connection refused".
  [[nodiscard]] std::string last_error() const;

 private:
  bool enabled_{false};
  std::optional<std::chrono::microseconds> watchdog_;
  mutable std::mutex error_mutex_;  // guards last_error_ (sends come from several threads)
  mutable std::string last_error_;
};

}  // namespace teleop::daemon
