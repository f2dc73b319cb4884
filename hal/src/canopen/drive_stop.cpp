// DriveSystem: quick stop and disable (stop_all), one deadline for every drive; what each drive's
// stop came to (StopReport).
#include <algorithm>
#include <optional>
#include <vector>

#include "drive_system_impl.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace teleop::hal::canopen {
namespace {

bool in_fault(const DriveRuntime& d) noexcept {
  return d.state == Cia402State::kFault || d.state == Cia402State::kFaultReactionActive;
}

/// The drive is where the stop takes it: quick stop active or switch on disabled (quick), ready
/// to switch on or switch on disabled (disable).
bool stop_reached(const DriveRuntime& d, bool quick) noexcept {
  return quick
             ? d.state == Cia402State::kQuickStopActive || d.state == Cia402State::kSwitchOnDisabled
             : d.state == Cia402State::kReadyToSwitchOn ||
                   d.state == Cia402State::kSwitchOnDisabled;
}

/// The controlword that stops the drive from its state. CiA 402: "shutdown" (0x06) is no
/// transition out of quick stop active; there the way to a de-energised drive is "disable
/// voltage" (transition 12 -> switch on disabled).
std::uint16_t stop_controlword(const DriveRuntime& d, bool quick) noexcept {
  return quick                                      ? controlword::kQuickStop
         : d.state == Cia402State::kQuickStopActive ? controlword::kDisableVoltage
                                                    : controlword::kShutdown;
}

/// Counts the outcomes of report.outcome[0, joints) into done, in_fault, ...
void count_outcomes(StopReport& report) noexcept {
  for (int i = 0; i < report.joints; ++i) {
    switch (report.outcome[static_cast<std::size_t>(i)]) {
      case StopOutcome::kDone:
        ++report.done;
        break;
      case StopOutcome::kInFault:
        ++report.in_fault;
        break;
      case StopOutcome::kNoResponse:
        ++report.no_response;
        break;
      case StopOutcome::kNotStarted:
        ++report.not_started;
        break;
    }
  }
}

}  // namespace

bool DriveSystem::Impl::refresh_answers(DriveRuntime& d) {
  try {
    refresh_status(d);
    return true;
  } catch (const CanopenError&) {
    return false;
  }
}

std::optional<StopOutcome> DriveSystem::Impl::send_stop(DriveRuntime& d, bool quick) {
  d.expect_enabled = false;
  if (!configured_ || (!d.energised && !in_fault(d))) {
    return StopOutcome::kNotStarted;  // never energised: nothing to stop, nothing to wait for
  }
  if (!refresh_answers(d) || d.heartbeat_timed_out) {
    return StopOutcome::kNoResponse;
  }
  if (in_fault(d)) {
    return StopOutcome::kInFault;
  }
  if (stop_reached(d, quick)) {
    return StopOutcome::kDone;
  }
  try {
    send_controlword(d, stop_controlword(d, quick));
    return std::nullopt;
  } catch (const CanopenError&) {
    return StopOutcome::kNoResponse;
  }
}

void DriveSystem::Impl::wait_stopped(bool quick, std::vector<bool>& waiting, StopReport& report) {
  // One deadline for all drives: the whole stop takes at most enable_timeout_ms (+ one SDO
  // timeout per drive and poll in SDO mode, where a drive that does not answer is dropped).
  const TimeNs deadline = clock_.now_ns() + config_.enable_timeout_ms * kMsNs;
  while (std::find(waiting.begin(), waiting.end(), true) != waiting.end()) {
    sleep_step(kServiceStepNs);
    const bool late = clock_.now_ns() >= deadline;
    for (std::size_t i = 0; i < drives_.size(); ++i) {
      if (!waiting[i]) {
        continue;
      }
      DriveRuntime& d = drives_[i];
      StopOutcome& out = report.outcome[i];
      const bool answers = refresh_answers(d) && !d.heartbeat_timed_out;
      if (answers && in_fault(d)) {
        out = StopOutcome::kInFault;
      } else if (answers && stop_reached(d, quick)) {
        out = StopOutcome::kDone;
      } else if (!answers || late) {
        out = StopOutcome::kNoResponse;
      } else {
        continue;
      }
      waiting[i] = false;
    }
    deliver_faults();
  }
}

StopReport DriveSystem::Impl::stop_all(bool quick) {
  begin_service(quick ? ServicePhase::kQuickStop : ServicePhase::kDisable);
  StopReport report{};
  report.joints = static_cast<int>(drives_.size());
  std::vector<bool> waiting(drives_.size(), false);
  sleep_step(kServiceStepNs);  // take in the latest statuswords first
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const std::optional<StopOutcome> outcome = send_stop(drives_[i], quick);
    if (outcome) {
      report.outcome[i] = *outcome;
    } else {
      waiting[i] = true;
    }
  }
  deliver_faults();
  wait_stopped(quick, waiting, report);
  count_outcomes(report);
  return report;
}

StopReport DriveSystem::disable() {
  return impl_->stop_all(false);
}

StopReport DriveSystem::quick_stop() {
  return impl_->stop_all(true);
}

}  // namespace teleop::hal::canopen
