// The master monitor: status, staleness, finiteness, jump and windowed speed of each sample.
#include "teleop/daemon/master_monitor.hpp"

namespace teleop::daemon {

MasterMonitor::MasterMonitor(const MasterSection& master, const SafetyConfig& safety)
    : stale_fault_ns_(static_cast<hal::TimeNs>(master.stale_fault_ms * 1e6)),
      jump_threshold_m_(master.jump_threshold_m),
      speed_(static_cast<std::int64_t>(safety.master_speed_window_ms * 1e6),
             safety.max_master_speed_m_s) {}

MasterVerdict MasterMonitor::evaluate(const hal::MasterSample& sample,
                                      hal::TimeNs now_ns) noexcept {
  switch (sample.status) {
    case hal::MasterStatus::kError:
      return {false, FaultReason::kMasterError};
    case hal::MasterStatus::kNotStarted:
    case hal::MasterStatus::kNotCalibrated:  // not followed; waits for the surgeon (inkwell)
      return {false, FaultReason::kNone};
    case hal::MasterStatus::kStale:
      // A short gap holds (the slave keeps its command); a long one is a fault.
      return {false, now_ns - fresh_ns_ > stale_fault_ns_ ? FaultReason::kMasterStale
                                                          : FaultReason::kNone};
    case hal::MasterStatus::kOk:
      break;
  }
  const control::Vector3 p = sample.position();
  if (!p.allFinite() || !sample.orientation().coeffs().allFinite()) {
    have_last_ = false;
    speed_.reset();
    return {false, FaultReason::kMasterInvalid};
  }
  fresh_ns_ = now_ns;
  if (sample.sequence == last_sequence_) {
    return {true, FaultReason::kNone};  // the same sample again: judged when it was new
  }
  const bool jumped = have_last_ && (p - last_position_).norm() > jump_threshold_m_;
  last_position_ = p;
  last_sequence_ = sample.sequence;
  if (jumped) {
    return {false, FaultReason::kMasterJump};
  }
  have_last_ = true;
  if (speed_.update(sample.timestamp_ns, p) > speed_.limit_m_s()) {
    return {false, FaultReason::kMasterSpeed};
  }
  return {true, FaultReason::kNone};
}

}  // namespace teleop::daemon
