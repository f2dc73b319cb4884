// TaskLimitReporter and the limit texts (ik_limit_report.hpp).
#include "teleop/daemon/ik_limit_report.hpp"

namespace teleop::daemon {

std::string_view limit_kind_text(bool upper, bool position) noexcept {
  if (position) {
    return upper ? "upper position limit" : "lower position limit";
  }
  return upper ? "velocity limit (moving up)" : "velocity limit (moving down)";
}

std::string limit_cause_text(const TaskLimitStatus& s) {
  if (s.joint < 0) {
    return {};
  }
  return "joint " + std::to_string(s.joint + 1) + " at its " +
         std::string(limit_kind_text(s.upper, s.position));
}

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
