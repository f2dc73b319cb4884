// sd_notify wrapper (see systemd_notifier.hpp).
#include "teleop/daemon/services/systemd_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace teleop::daemon {

SystemdNotifier::SystemdNotifier() noexcept {
  const char* socket = std::getenv("NOTIFY_SOCKET");  // NOLINT(concurrency-mt-unsafe)
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    watchdog_ = std::chrono::microseconds(static_cast<std::int64_t>(usec));
  }
}

bool SystemdNotifier::send(std::string_view assignments) const {
  if (!enabled_) {
    return false;
  }
  const std::string text(assignments);
  const int rc = sd_notify(0, text.c_str());
  if (rc < 0) {
    const std::lock_guard<std::mutex> lock(error_mutex_);
    last_error_ = std::string("sd_notify: ") + std::strerror(-rc);  // NOLINT(concurrency-mt-unsafe)
    return false;
  }
  return rc > 0;
}

bool SystemdNotifier::ready(std::string_view status) const {
  std::string msg = "READY=1";
  if (!status.empty()) {
    msg += "\nSTATUS=";
    msg += status;
  }
  return send(msg);
}

bool SystemdNotifier::status(std::string_view status) const {
  return send(std::string("STATUS=") + std::string(status));
}

bool SystemdNotifier::watchdog() const {
  return send("WATCHDOG=1");
}

bool SystemdNotifier::stopping(std::string_view status) const {
  std::string msg = "STOPPING=1";
  if (!status.empty()) {
    msg += "\nSTATUS=";
    msg += status;
  }
  return send(msg);
}

std::string SystemdNotifier::last_error() const {
  const std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

}  // namespace teleop::daemon
