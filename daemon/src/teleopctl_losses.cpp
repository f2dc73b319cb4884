// teleopctl status: recording and journal lines (see teleopctl_losses.hpp).
#include "teleopctl_losses.hpp"

#include <cstdint>
#include <cstdio>
#include <string>

namespace teleop::tools {
namespace {

std::string fixed(double v, int digits) {
  std::string text(32, '\0');
  const int n = std::snprintf(text.data(), text.size(), "%.*f", digits, v);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0U);
  return text;
}

}  // namespace

void print_recording_status(const nlohmann::json& r, std::ostream& out) {
  out << "recording:    ";
  if (!r.value("available", false)) {
    out << "not available\n";
    return;
  }
  // Older daemons send no state: "active" or nothing.
  const std::string state =
      r.value("state", std::string(r.value("active", false) ? "recording" : "off"));
  out << state;
  const std::string path = r.value("path", std::string());
  if (state != "off" && !path.empty()) {
    const auto bytes = r.value("bytes", std::uint64_t{0});
    out << " " << path << " (" << r.value("rows_written", std::uint64_t{0}) << " rows, "
        << fixed(static_cast<double>(bytes) / (1024.0 * 1024.0), 1) << " MiB, "
        << r.value("dropped", std::uint64_t{0}) << " dropped)";
  }
  out << "\n";
  const double blocked_s = r.value("writer_blocked_s", 0.0);
  if (blocked_s >= 0.5) {
    out << "              WRITER BLOCKED in write() for " << fixed(blocked_s, 1)
        << " s (disk stalled?): rows are dropped and counted\n";
  }
  const std::string error = r.value("error", std::string());
  if (!error.empty() && state.find(error) == std::string::npos) {
    out << "              error: " << error << "\n";
  }
}

void print_log_status(const nlohmann::json& log, std::ostream& out) {
  const auto n = [&log](const char* key) { return log.value(key, std::uint64_t{0}); };
  out << "journal:      " << n("events_logged") << " events logged, " << n("events_suppressed")
      << " suppressed (rate limit), " << n("events_dropped") << " dropped (event queue full), "
      << n("lines_lost") << " lines lost (log queue overrun)\n";
}

}  // namespace teleop::tools
