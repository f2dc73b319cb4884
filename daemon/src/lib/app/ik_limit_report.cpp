// TaskLimitReporter and the limit texts (ik_limit_report.hpp).
#include "teleop/daemon/app/ik_limit_report.hpp"

namespace teleop::daemon {

bool TaskLimitReporter::update(const control::TaskOutcome& outcome, bool following,
                               hal::TimeNs now_ns) noexcept {
  const bool limited = following && outcome.limited && outcome.limit_joint >= 0;
  if (!limited) {
    status_.limited = false;
    pending_ = false;
    return false;
  }
  const bool new_cause = !status_.limited || status_.joint != outcome.limit_joint ||
                         status_.upper != outcome.limit_upper ||
                         status_.position != outcome.limit_position;
  status_.limited = true;
  status_.joint = static_cast<std::int8_t>(outcome.limit_joint);
  status_.upper = outcome.limit_upper;
  status_.position = outcome.limit_position;
  ++status_.cycles;
  pending_ = pending_ || new_cause;
  if (!pending_ || (reported_once_ && now_ns - last_report_ns_ < kReportIntervalNs)) {
    return false;  // nothing new, or said within the interval (said when it has passed)
  }
  pending_ = false;
  reported_once_ = true;
  last_report_ns_ = now_ns;
  return true;
}

}  // namespace teleop::daemon
