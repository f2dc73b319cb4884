// Service steps, their bounds and the shared progress record (see service_phase.hpp).
#include "teleop/daemon/services/service_phase.hpp"

#include <cstdio>
#include <utility>

#include "teleop/core/enum_names.hpp"

namespace teleop::daemon {

namespace {

constexpr teleop::EnumNames<ServiceStep, 7> kServiceStepNames{{
    {ServiceStep::kNone, "none"},
    {ServiceStep::kStartUp, "start-up"},
    {ServiceStep::kFaultReset, "fault reset"},
    {ServiceStep::kQuickStop, "quick stop"},
    {ServiceStep::kDisable, "disable"},
    {ServiceStep::kMasterStop, "master stop"},
    {ServiceStep::kExit, "exit"},
}};

}  // namespace

const char* to_string(ServiceStep step) noexcept {
  return teleop::to_name(kServiceStepNames, step, "?").data();  // a literal: NUL-terminated
}

std::int64_t step_bound_ms(const DaemonConfig& cfg, ServiceStep step) noexcept {
  const auto& sys = cfg.can.system;
  // DriveSystem waits for every drive at once, each wait bounded by enable_timeout_ms; enable()
  // also reads and writes one SDO pair per drive, one drive after the other.
  const std::int64_t transition = sys.enable_timeout_ms;
  const auto drives = static_cast<std::int64_t>(sys.drives.size());
  switch (step) {
    case ServiceStep::kNone:
    case ServiceStep::kStartUp:
      return 0;  // not bounded here: before READY=1 systemd's TimeoutStartSec= bounds it
    case ServiceStep::kFaultReset:
      // fault reset wait + up to four enable transitions + target := actual over SDO
      return 5 * transition + 2 * drives * sys.sdo_timeout_ms + kServiceStepMarginMs;
    case ServiceStep::kQuickStop:
    case ServiceStep::kDisable:
      return transition + kServiceStepMarginMs;
    case ServiceStep::kMasterStop:
      return kServiceStepMarginMs;
    case ServiceStep::kExit:
      return 2 * kServiceStepMarginMs;
  }
  return 0;
}

std::int64_t remaining_shutdown_bound_ms(const DaemonConfig& cfg, ServiceStep step) noexcept {
  constexpr ServiceStep kOrder[] = {ServiceStep::kQuickStop, ServiceStep::kDisable,
                                    ServiceStep::kMasterStop, ServiceStep::kExit};
  std::int64_t sum = 0;
  bool counting = false;
  for (const ServiceStep s : kOrder) {
    counting = counting || s == step;
    if (counting) {
      sum += step_bound_ms(cfg, s);
    }
  }
  return sum;
}

std::string step_status_text(ServiceStep step, int drives, std::int64_t bound_ms) {
  char text[160];
  const double bound_s = static_cast<double>(bound_ms) * 1e-3;
  switch (step) {
    case ServiceStep::kStartUp:
      std::snprintf(text, sizeof(text), "starting: boot-up, configuration and enable of %d drives",
                    drives);
      break;
    case ServiceStep::kFaultReset:
      std::snprintf(text, sizeof(text),
                    "fault reset: waiting for %d drives to reset and re-enable (at most %.1f s)",
                    drives, bound_s);
      break;
    case ServiceStep::kQuickStop:
      std::snprintf(text, sizeof(text),
                    "stopping: waiting for %d drives to reach quick stop (at most %.1f s)", drives,
                    bound_s);
      break;
    case ServiceStep::kDisable:
      std::snprintf(text, sizeof(text),
                    "stopping: waiting for %d drives to disable (at most %.1f s)", drives, bound_s);
      break;
    case ServiceStep::kMasterStop:
      std::snprintf(text, sizeof(text), "stopping: stopping the master device (at most %.1f s)",
                    bound_s);
      break;
    case ServiceStep::kExit:
      std::snprintf(text, sizeof(text), "stopped: writing the summary, exiting");
      break;
    case ServiceStep::kNone:
      text[0] = '\0';
      break;
  }
  return text;
}

void ServiceProgress::begin(ServiceStep step, std::int64_t bound_ms, std::string text) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    text_ = std::move(text);
  }
  // A bound of 0 never counts as progress (the step is bounded elsewhere).
  deadline_ns_.store(bound_ms > 0 ? clock_.now_ns() + bound_ms * 1'000'000 : 0,
                     std::memory_order_release);
  steps_.fetch_add(1, std::memory_order_relaxed);
  step_.store(step, std::memory_order_release);
}

void ServiceProgress::end() noexcept {
  step_.store(ServiceStep::kNone, std::memory_order_release);
  deadline_ns_.store(0, std::memory_order_release);
}

bool ServiceProgress::within_bound() const noexcept {
  if (step_.load(std::memory_order_acquire) == ServiceStep::kNone) {
    return false;
  }
  const hal::TimeNs deadline = deadline_ns_.load(std::memory_order_acquire);
  return deadline > 0 && clock_.now_ns() < deadline;
}

std::string ServiceProgress::text() const {
  if (step_.load(std::memory_order_acquire) == ServiceStep::kNone) {
    return {};
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  return text_;
}

}  // namespace teleop::daemon
