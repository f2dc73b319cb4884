#pragma once
// teleopctl status: the recording and journal lines, with every loss the daemon counted (rows
// dropped, a stalled or failed writer, events dropped, log lines lost).
#include <nlohmann/json.hpp>
#include <ostream>

namespace teleop::tools {

/// "recording:    recording /var/lib/teleopd/run.csv (1200 rows, 0.4 MiB, 0 dropped)", the
/// state and error of a stopped, capped or failed recording, a writer blocked in write().
void print_recording_status(const nlohmann::json& recording, std::ostream& out);

/// "journal:      1200 events logged, 3 suppressed (rate limit), 0 dropped (event queue full),
/// 0 lines lost (log queue overrun)" from the reply's `log` member.
void print_log_status(const nlohmann::json& log, std::ostream& out);

}  // namespace teleop::tools
