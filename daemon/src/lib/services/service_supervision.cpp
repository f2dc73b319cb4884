// Scheduling, progress and systemd notifications around the service steps (see
// service_supervision.hpp).
#include "teleop/daemon/services/service_supervision.hpp"

#include <cstring>
#include <exception>
#include <utility>

#include "teleop/daemon/loop/rt_setup.hpp"

namespace teleop::daemon {

ServiceSupervision::ServiceSupervision(const DaemonConfig& cfg, const SystemdNotifier& notifier,
                                       ServiceProgress& progress, Warn warn)
    : cfg_(cfg), notifier_(notifier), progress_(progress), warn_(std::move(warn)) {}

void ServiceSupervision::warn(const std::string& text) const {
  if (warn_) {
    warn_(text);
  }
}

void ServiceSupervision::begin_stop(const std::string& why) noexcept {
  try {
    const std::int64_t bound_ms = shutdown_bound_ms(cfg_);
    (void)notifier_.send("STOPPING=1\nSTATUS=stopping: " + why +
                         "\nEXTEND_TIMEOUT_USEC=" + std::to_string(bound_ms * 1000));
  } catch (const std::exception&) {
    (void)notifier_.stopping();  // out of memory: still say that we stop
  }
}

void ServiceSupervision::begin_step(ServiceStep step) noexcept {
  if (realtime_ && !dropped_) {
    const int err = use_normal_scheduling();
    if (err == 0) {
      dropped_ = true;
      ++changes_;
    } else {
      warn(std::string("cannot leave SCHED_FIFO for the ") + to_string(step) + ": " +
           std::strerror(err));  // NOLINT(concurrency-mt-unsafe)
    }
  }
  try {
    const std::int64_t bound_ms = step_bound_ms(cfg_, step);
    std::string text =
        step_status_text(step, static_cast<int>(cfg_.can.system.drives.size()), bound_ms);
    std::string message = "STATUS=" + text;
    if (is_shutdown_step(step)) {
      message +=
          "\nEXTEND_TIMEOUT_USEC=" + std::to_string(remaining_shutdown_bound_ms(cfg_, step) * 1000);
    }
    progress_.begin(step, bound_ms, std::move(text));
    (void)notifier_.send(message);
  } catch (const std::exception&) {
    progress_.begin(step, step_bound_ms(cfg_, step), {});
  }
}

void ServiceSupervision::end_steps() noexcept {
  progress_.end();
  if (dropped_) {
    const int err = use_fifo_scheduling(cfg_.loop.priority);
    if (err == 0) {
      dropped_ = false;
      ++changes_;
    } else {
      warn("cannot take SCHED_FIFO " + std::to_string(cfg_.loop.priority) +
           " back for the loop: " + std::strerror(err) +  // NOLINT(concurrency-mt-unsafe)
           "; the loop runs at normal priority");
    }
  }
}

}  // namespace teleop::daemon
