// DriveSystem: the blocking CiA 402 services (enable, fault reset; quick stop and disable are in
// drive_stop.cpp) and the delivery of the faults they see, and the text of a boot-up time-out in
// configure().
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "drive_system_impl.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace teleop::hal::canopen {

// The names are string literals, so each view's data() ends in a NUL.
const char* service_phase_name(ServicePhase phase) noexcept {
  return teleop::to_name(kServicePhaseNames, phase, "service").data();
}

const char* stop_outcome_name(StopOutcome outcome) noexcept {
  return teleop::to_name(kStopOutcomeNames, outcome).data();
}

bool fault_stops_service(const DriveFault& fault) noexcept {
  switch (fault.kind) {
    case FaultKind::kTxQueueFull:
    case FaultKind::kErrorPassive:
    case FaultKind::kInvalidCommand:
    case FaultKind::kCommandLimited:
      return false;
    case FaultKind::kEmcy:
      return fault.code != 0;  // 0x0000 = error reset
    default:
      return true;
  }
}

void DriveSystem::Impl::begin_service(ServicePhase phase) {
  phase_ = phase;
  service_faults_.clear();
  armed_ = false;
  have_stop_fault_ = false;
  drive_fault_stops_ = true;
  deliver_faults();  // what the cycle queued after its last read_feedback()
}

void DriveSystem::Impl::deliver_faults() {
  if (pending_.empty()) {
    return;
  }
  const FaultList batch = pending_;
  pending_.clear();
  for (int i = 0; i < batch.count; ++i) {
    const DriveFault& f = batch.items[static_cast<std::size_t>(i)];
    service_faults_.push(f);
    if (armed_ && !have_stop_fault_ && fault_stops_service(f) &&
        (drive_fault_stops_ || f.kind != FaultKind::kDriveFault)) {
      stop_fault_ = f;
      have_stop_fault_ = true;
    }
    if (sink_) {
      sink_(phase_, f, describe(f));
    }
  }
  if (batch.overflow > 0 && sink_) {
    DriveFault lost{};
    lost.kind = FaultKind::kSendFailed;
    lost.name = "faults lost";
    sink_(phase_, lost,
          std::to_string(batch.overflow) + " more faults in one poll were not listed (capacity " +
              std::to_string(FaultList::kCapacity) + ")");
  }
}

void DriveSystem::Impl::throw_if_stopping_fault(const std::string& during) {
  if (!have_stop_fault_) {
    return;
  }
  have_stop_fault_ = false;
  throw DriveStateError(during + ": " + describe(stop_fault_), stop_fault_.node);
}

void DriveSystem::set_service_fault_sink(ServiceFaultSink sink) {
  impl_->sink_ = std::move(sink);
}

const FaultList& DriveSystem::last_service_faults() const noexcept {
  return impl_->service_faults_;
}

void DriveSystem::enable() {
  Impl& m = *impl_;
  m.begin_service(ServicePhase::kEnable);
  if (!m.configured_) {
    throw DriveStateError("enable() before configure(): configure the drives first", 0);
  }
  m.sleep_step(kServiceStepNs);  // take in the latest statuswords first
  // target := actual, so the drive does not jump when it enables.
  for (DriveRuntime& d : m.drives_) {
    SdoClient& sdo = *m.buses_[static_cast<std::size_t>(d.bus)].sdo;
    d.position = sdo.upload_i32(d.node, od::kPositionActual, 0);
    d.target = d.position;
    sdo.download(d.node, od::kTargetPosition, 0, static_cast<std::uint32_t>(d.target), 4);
    m.commanded_[static_cast<std::size_t>(d.config->joint)] =
        counts_to_joint(d.config->joint, d.position);
    d.expect_enabled = false;
    d.left_reported = false;
    m.refresh_status(d);
  }
  // A drive already in fault now is reset below (its fault was reported when seen); from here on
  // any new fault stops the enabling.
  m.deliver_faults();
  m.arm_stopping_faults();
  // One transition per confirmed statusword, each with its own timeout.
  struct Step {
    Cia402State sent_in{Cia402State::kUnknown};
    TimeNs deadline{0};
    std::uint16_t cw{0};
  };
  std::vector<Step> steps(m.drives_.size());
  const TimeNs timeout = m.config_.enable_timeout_ms * kMsNs;
  while (true) {
    bool all = true;
    for (std::size_t i = 0; i < m.drives_.size(); ++i) {
      DriveRuntime& d = m.drives_[i];
      Step& s = steps[i];
      m.refresh_status(d);
      m.deliver_faults();
      m.throw_if_stopping_fault("enabling stopped");
      if (d.heartbeat_timed_out) {
        throw DriveStateError(m.who(d) + ": no heartbeat for more than " +
                                  std::to_string(m.config_.heartbeat_timeout_ms) +
                                  " ms, not enabled: check its power and cabling",
                              d.node);
      }
      if (d.state == Cia402State::kOperationEnabled) {
        continue;
      }
      all = false;
      const TimeNs now = m.clock_.now_ns();
      if (d.state != s.sent_in || s.deadline == 0) {
        s.cw = next_enable_controlword(d.state);
        if (d.state == Cia402State::kFault) {
          m.send_controlword(d, controlword::kDisableVoltage);  // bit 7 low, then the edge
        }
        m.send_controlword(d, s.cw);
        s.sent_in = d.state;
        s.deadline = now + timeout;
      } else if (now >= s.deadline) {
        throw DriveStateError(m.who(d) + ": no transition out of '" + cia402_state_name(d.state) +
                                  "' within " + std::to_string(m.config_.enable_timeout_ms) +
                                  " ms after controlword " + hex(s.cw, 4) + " (statusword " +
                                  hex(d.statusword, 4) +
                                  "); check the drive's enable input, STO and error log",
                              d.node);
      }
    }
    if (all) {
      break;
    }
    m.sleep_step(kServiceStepNs);
    m.throw_if_stopping_fault("enabling stopped");
  }
  for (DriveRuntime& d : m.drives_) {
    d.expect_enabled = true;
    d.left_reported = false;
  }
  m.deliver_faults();
}

void DriveSystem::fault_reset() {
  Impl& m = *impl_;
  m.begin_service(ServicePhase::kFaultReset);
  m.sleep_step(kServiceStepNs);  // take in the latest statuswords first
  for (DriveRuntime& d : m.drives_) {
    m.refresh_status(d);
  }
  m.deliver_faults();
  m.arm_stopping_faults();  // the faults being reset were reported; a new one stops the reset
  for (DriveRuntime& d : m.drives_) {
    if (d.state == Cia402State::kFault) {
      d.expect_enabled = false;
      m.send_controlword(d, controlword::kDisableVoltage);
      m.send_controlword(d, controlword::kFaultReset);
    }
  }
  const TimeNs deadline = m.clock_.now_ns() + m.config_.enable_timeout_ms * kMsNs;
  while (true) {
    bool all = true;
    for (DriveRuntime& d : m.drives_) {
      m.refresh_status(d);
      m.deliver_faults();
      m.throw_if_stopping_fault("fault reset stopped");
      if (d.state != Cia402State::kFault && d.state != Cia402State::kFaultReactionActive) {
        continue;
      }
      all = false;
      if (m.clock_.now_ns() >= deadline) {
        throw DriveStateError(m.who(d) + " did not leave '" + cia402_state_name(d.state) +
                                  "' within " + std::to_string(m.config_.enable_timeout_ms) +
                                  " ms of the fault reset (statusword " + hex(d.statusword, 4) +
                                  "): the cause is still present; see the drive's error log",
                              d.node);
      }
    }
    if (all) {
      break;
    }
    m.sleep_step(kServiceStepNs);
    m.throw_if_stopping_fault("fault reset stopped");
  }
  m.deliver_faults();
}

std::string DriveSystem::Impl::boot_timeout_text(const DriveRuntime& d) const {
  std::string text = "no boot-up message from " + who(d) + " within " +
                     std::to_string(config_.boot_timeout_ms) +
                     " ms of NMT reset communication: check power, node id, bitrate and "
                     "termination";
  if (d.stale_boot_stamp_ns != 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  " (a boot-up taken in %.1f ms after the reset was sent did not count: its "
                  "receive stamp is %.1f ms before the reset; are the receive stamps right?)",
                  static_cast<double>(d.stale_boot_taken_ns - d.reset_sent_ns) * 1e-6,
                  static_cast<double>(d.reset_sent_ns - d.stale_boot_stamp_ns) * 1e-6);
    text += buf;
  }
  return text;
}

}  // namespace teleop::hal::canopen
