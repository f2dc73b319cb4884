// The master monitor: status, staleness, finiteness, position jump, orientation step, and the
// windowed speed and angular speed of each sample.
#include "teleop/daemon/app/master_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::daemon {

MasterMonitor::MasterMonitor(const MasterSection& master, const SafetyConfig& safety)
    : stale_fault_ns_(static_cast<hal::TimeNs>(master.stale_fault_ms * 1e6)),
      stale_age_ns_(static_cast<hal::TimeNs>(master.hal.stale_age_ms * 1e6)),
      jump_threshold_m_(master.jump_threshold_m),
      orientation_jump_rad_(master.orientation_jump_rad),
      speed_(static_cast<std::int64_t>(safety.master_speed_window_ms * 1e6),
             safety.max_master_speed_m_s),
      angular_(static_cast<std::int64_t>(safety.master_speed_window_ms * 1e6),
               safety.max_master_angular_speed_rad_s) {}

bool MasterMonitor::turned_too_far(const teleop::Quaternion& q, hal::TimeNs t_ns,
                                   hal::TimeNs now_ns) noexcept {
  orientation_step_rad_ =
      control::MasterAngularSpeedMonitor::rotation_between(last_orientation_, q).norm();
  // The hand's fastest turn over the time it had: the device's timestamps, never more than the
  // loop saw pass plus the age a fresh sample may have had when it was read.
  const hal::TimeNs device_gap_ns = std::max<hal::TimeNs>(t_ns - last_timestamp_ns_, 0);
  orientation_gap_ns_ = std::min(device_gap_ns, now_ns - last_new_ns_ + stale_age_ns_);
  orientation_step_limit_rad_ =
      std::max(orientation_jump_rad_,
               angular_.limit_rad_s() * static_cast<double>(orientation_gap_ns_) * 1e-9);
  return orientation_step_rad_ > orientation_step_limit_rad_;
}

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
  const teleop::Vector3 p = sample.position();
  const teleop::Quaternion q = sample.orientation();
  if (!p.allFinite() || !q.coeffs().allFinite() || !(std::abs(q.norm() - 1.0) <= kUnitTolerance)) {
    have_last_ = false;
    speed_.reset();
    angular_.reset();
    return {false, FaultReason::kMasterInvalid};
  }
  fresh_ns_ = now_ns;
  if (sample.sequence == last_sequence_) {
    return {true, FaultReason::kNone};  // the same sample again: judged when it was new
  }
  // The jump threshold is per sample; after a gap (a loop stall, a late device) the hand had the
  // gap's time at the speed limit: the step allowed is the larger of the two, over the same
  // capped gap as the orientation's.
  const hal::TimeNs gap_ns =
      std::min(std::max<hal::TimeNs>(sample.timestamp_ns - last_timestamp_ns_, 0),
               now_ns - last_new_ns_ + stale_age_ns_);
  jump_limit_m_ =
      std::max(jump_threshold_m_, speed_.limit_m_s() * static_cast<double>(gap_ns) * 1e-9);
  const bool jumped = have_last_ && (p - last_position_).norm() > jump_limit_m_;
  const bool turned = have_last_ && !jumped && turned_too_far(q, sample.timestamp_ns, now_ns);
  last_position_ = p;
  last_orientation_ = q;
  last_timestamp_ns_ = sample.timestamp_ns;
  last_new_ns_ = now_ns;
  last_sequence_ = sample.sequence;
  if (jumped) {
    return {false, FaultReason::kMasterJump};
  }
  if (turned) {
    return {false, FaultReason::kMasterOrientationJump};
  }
  have_last_ = true;
  const bool too_fast = speed_.update(sample.timestamp_ns, p) > speed_.limit_m_s();
  const bool turned_too_fast = angular_.update(sample.timestamp_ns, q) > angular_.limit_rad_s();
  if (too_fast) {
    return {false, FaultReason::kMasterSpeed};
  }
  if (turned_too_fast) {
    return {false, FaultReason::kMasterAngularSpeed};
  }
  return {true, FaultReason::kNone};
}

}  // namespace teleop::daemon
