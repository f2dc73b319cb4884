#pragma once
// What kept the tool tip or the orientation from its demand (the tip-first IK's TaskOutcome), as
// the status interface, the journal, the recording and the run summary say it: per task, whether
// it is limited now, by which joint and which of its limits, and in how many following cycles.
// The journal line is rate-limited: on the rising edge or a new cause, at most once per
// kReportIntervalNs. RT-safe (no allocation) except limit_cause_text().
#include <cstdint>
#include <string>
#include <string_view>

#include "teleop/control/priority_ik.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"
#include "teleop/daemon/exchange/task_limit_text.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::daemon {

/// Tracks one task and decides when to log it.
class TaskLimitReporter {
 public:
  /// The journal repeats a persisting limit at most this often [ns].
  static constexpr hal::TimeNs kReportIntervalNs = 1'000'000'000;

  /// One cycle: `outcome` of the step when `following`, else clears `limited`. Returns true when
  /// this cycle should be logged: limited, newly so or by a new cause (or by one suppressed
  /// before), and nothing logged within kReportIntervalNs.
  bool update(const control::TaskOutcome& outcome, bool following, hal::TimeNs now_ns) noexcept;

  /// The status.
  [[nodiscard]] const TaskLimitStatus& status() const noexcept { return status_; }

 private:
  TaskLimitStatus status_;
  hal::TimeNs last_report_ns_{0};
  bool reported_once_{false};
  bool pending_{false};  ///< a cause not yet logged (suppressed by the interval)
};

}  // namespace teleop::daemon
