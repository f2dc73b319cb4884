// Watchdog supervisor (see systemd_watchdog.hpp).
#include "teleop/daemon/services/systemd_watchdog.hpp"

#include <utility>

#include "teleop/daemon/loop/rt_setup.hpp"

namespace teleop::daemon {
namespace {

std::chrono::milliseconds default_period(const SystemdNotifier& notifier,
                                         std::chrono::milliseconds requested) {
  if (requested.count() > 0) {
    return requested;
  }
  if (const auto wd = notifier.watchdog_interval()) {
    // Half the interval, as sd_watchdog_enabled(3) recommends; at least 1 ms.
    const auto half = std::chrono::duration_cast<std::chrono::milliseconds>(*wd / 2);
    return half.count() > 0 ? half : std::chrono::milliseconds{1};
  }
  return std::chrono::milliseconds{500};
}

}  // namespace

WatchdogSupervisor::WatchdogSupervisor(const SystemdNotifier& notifier,
                                       const std::atomic<std::uint64_t>& cycles,
                                       StatusProvider status,
                                       std::chrono::milliseconds check_period)
    : notifier_(notifier),
      cycles_(cycles),
      status_(std::move(status)),
      period_(default_period(notifier, check_period)) {}

WatchdogSupervisor::~WatchdogSupervisor() {
  stop();
}

void WatchdogSupervisor::start() {
  if (thread_.joinable()) {
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_requested_ = false;
  }
  thread_ = std::thread([this] { run(); });
}

void WatchdogSupervisor::stop() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_requested_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void WatchdogSupervisor::run() {
  if (fifo_priority_ > 0) {
    // Best effort: refused (no CAP_SYS_NICE) it keeps the inherited scheduling, as the loop does.
    (void)use_fifo_scheduling(fifo_priority_);
  }
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_requested_) {
    lock.unlock();
    check_once();
    lock.lock();
    wake_.wait_for(lock, period_, [this] { return stop_requested_; });
  }
}

void WatchdogSupervisor::check_once() {
  checks_.fetch_add(1, std::memory_order_relaxed);
  const std::uint64_t now = cycles_.load(std::memory_order_acquire);
  // The first look has nothing to compare with: it only records the counter.
  const bool advanced = !first_check_ && now != last_cycles_;
  // A service step (the cycle stands still) counts as progress only within its bound.
  const ServiceStep step = progress_ != nullptr ? progress_->step() : ServiceStep::kNone;
  const bool serving = progress_ != nullptr && progress_->within_bound();
  if (!first_check_ && !advanced && !serving) {
    stalls_.fetch_add(1, std::memory_order_relaxed);
  }
  first_check_ = false;
  last_cycles_ = now;
  if ((advanced || serving) && notifier_.watchdog_interval()) {
    if (notifier_.watchdog()) {
      pets_.fetch_add(1, std::memory_order_relaxed);
      if (!advanced) {
        service_pets_.fetch_add(1, std::memory_order_relaxed);
        if (is_shutdown_step(step)) {
          shutdown_pets_.fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
  }
  std::string line;
  if (step != ServiceStep::kNone) {
    line = progress_->text();
  } else if (status_) {
    line = status_();
  }
  if (!line.empty() && line != last_status_) {
    if (notifier_.status(line)) {
      status_updates_.fetch_add(1, std::memory_order_relaxed);
    }
    last_status_ = std::move(line);
  }
}

WatchdogStats WatchdogSupervisor::stats() const noexcept {
  WatchdogStats s;
  s.checks = checks_.load(std::memory_order_relaxed);
  s.pets = pets_.load(std::memory_order_relaxed);
  s.stalls = stalls_.load(std::memory_order_relaxed);
  s.status_updates = status_updates_.load(std::memory_order_relaxed);
  s.service_pets = service_pets_.load(std::memory_order_relaxed);
  s.shutdown_pets = shutdown_pets_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace teleop::daemon
