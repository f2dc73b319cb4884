// teleopctl status for people (see teleopctl_status.hpp), one step per group of lines.
#include "teleopctl_status.hpp"

#include <array>
#include <cstdio>
#include <string>

#include "teleop/core/number_text.hpp"
#include "teleopctl_fixture.hpp"
#include "teleopctl_losses.hpp"

namespace teleop::tools {
namespace {

using nlohmann::json;

/// `v` with `digits` decimals (digits < 0: the shortest general form of every message).
std::string num(double v, int digits) {
  return digits >= 0 ? teleop::format_fixed(v, digits) : teleop::format_number(v);
}

std::string timing(const json& t) {
  return num(t.value("p50_us", 0.0), 1) + " / " + num(t.value("p99_us", 0.0), 1) + " / " +
         num(t.value("max_us", 0.0), 1) + " us";
}

/// "state:", then the scale, the clutch and the master.
void print_state(const json& s, std::ostream& out) {
  out << "state:        " << s.value("state", "?");
  if (const std::string reason = s.value("reason", ""); !reason.empty()) {
    out << " (" << reason << ")";
  }
  out << "\n";
  out << "scale k:      " << scale_text(s.value("scale_k", json()))
      << "    clutch: " << (s.value("clutch_engaged", false) ? "engaged" : "out")
      << "    master: " << (s.value("master_valid", false) ? "valid" : "not valid");
  if (s.contains("master")) {
    const json& m = s.at("master");
    const std::string st = m.value("status", "");
    if (!st.empty() && st != "ok") {
      out << " (" << st << ")";
    }
    if (const std::string msg = m.value("message", ""); !msg.empty()) {
      out << "\n  master:     " << msg;
    }
  }
  out << "\n";
}

/// "loop:" and its timing lines.
void print_loop(const json& loop, std::ostream& out) {
  out << "loop:         " << loop.value("cycles", 0ULL) << " cycles, "
      << loop.value("overruns", 0ULL) << " overruns, period "
      << num(loop.value("period_us", 0.0), 0) << " us, " << loop.value("stalls", 0ULL)
      << " stalls (longest " << num(loop.value("longest_stall_ms", 0.0), 1) << " ms)\n";
  out << "  wake-up     p50 / p99 / max " << timing(loop.at("wake_latency")) << "\n";
  out << "  compute     p50 / p99 / max " << timing(loop.at("compute")) << "\n";
  if (loop.contains("sample_age")) {
    out << "  sample age  p50 / p99 / max " << timing(loop.at("sample_age"))
        << " (master sample to the targets on the bus)\n";
  }
}

/// "vs the hand:" and "tracking:" (the status member `tracking_error`).
void print_tracking(const json& e, std::ostream& out) {
  if (e.contains("hand")) {
    const json& h = e.at("hand");
    out << "vs the hand:  measured rms " << num(h.value("measured_rms_m", 0.0) * 1e3, 3)
        << " mm, max " << num(h.value("measured_max_m", 0.0) * 1e3, 3) << " mm (settled "
        << num(h.value("measured_settled_max_m", 0.0) * 1e3, 3) << " mm); commanded rms "
        << num(h.value("command_rms_m", 0.0) * 1e3, 3) << " mm, max "
        << num(h.value("command_max_m", 0.0) * 1e3, 3) << " mm\n";
  }
  out << "tracking:     now " << num(e.value("current_m", 0.0) * 1e3, 3) << " mm, rms "
      << num(e.value("rms_m", 0.0) * 1e3, 3) << " mm, max " << num(e.value("max_m", 0.0) * 1e3, 3)
      << " mm (measured vs the filtered master)\n";
  if (e.contains("command_rms_m")) {
    out << "              commanded rms " << num(e.value("command_rms_m", 0.0) * 1e3, 4)
        << " mm, max " << num(e.value("command_max_m", 0.0) * 1e3, 4)
        << " mm (commanded vs the filtered master, predicted)\n";
  }
}

/// "latency:", "ik:" and "guard:", each when the daemon sends it.
void print_latency_ik_guard(const json& s, std::ostream& out) {
  if (s.contains("latency")) {
    const json& l = s.at("latency");
    out << "latency:      identified " << num(l.value("identified_s", 0.0) * 1e3, 2) << " ms"
        << (l.value("identified_valid", false) ? "" : " (not yet valid)") << ", compensated "
        << num(l.value("compensated_s", 0.0) * 1e3, 2) << " ms (mode " << l.value("mode", "?")
        << ", configured " << num(l.value("configured_s", 0.0) * 1e3, 2) << " ms)\n";
  }
  if (s.contains("ik")) {
    // What kept the tool tip / the orientation from its demand (tip-first IK).
    const json& ik = s.at("ik");
    auto task = [&](const char* name) {
      const json& t = ik.value(name, json::object());
      std::string text = t.value("limited", false) ? "LIMITED: " + t.value("cause", std::string{})
                                                   : std::string("free");
      const std::string last = t.value("cause", std::string{});
      if (!t.value("limited", false) && !last.empty()) {
        text += " (last: " + last + ")";
      }
      return text + ", " + std::to_string(t.value("cycles", 0ULL)) + " cycles limited";
    };
    out << "ik:           tip " << task("tip") << "; orientation " << task("orientation") << "\n";
  }
  if (s.contains("guard")) {
    const json& g = s.at("guard");
    out << "guard:        master " << num(g.value("master_speed_m_s", 0.0), 3)
        << " m/s, tip speed limited in " << g.value("tip_speed_limited_cycles", 0ULL)
        << " cycles\n";
  }
}

/// "buses:" and the drives table.
void print_buses_and_drives(const json& s, std::ostream& out) {
  out << "buses:       ";
  for (const auto& b : s.at("buses")) {
    out << " " << b.value("name", "?") << " " << num(b.value("load_percent", 0.0), 1) << " %"
        << (b.value("bus_off", false) ? " BUS-OFF" : "");
  }
  out << "\n";
  out << "drives:\n";
  std::array<char, 256> row{};
  (void)std::snprintf(row.data(), row.size(), "  %-4s %-3s %-24s %-6s %12s %12s\n", "node", "bus",
                      "state", "fault", "position", "command");
  out << row.data();
  for (const auto& d : s.at("drives")) {
    // snprintf truncates a long state name to the row buffer; the row stays terminated.
    (void)std::snprintf(row.data(), row.size(), "  %-4d %-3d %-24s %-6s %12.6f %12.6f\n",
                        d.value("node_id", 0), d.value("bus", 0), d.value("state", "?").c_str(),
                        d.value("fault", false) ? "FAULT" : "-", d.value("position", 0.0),
                        d.value("command", 0.0));
    out << row.data();
  }
}

}  // namespace

std::string scale_text(const json& scale_k) {
  if (scale_k.is_number()) {
    return num(scale_k.get<double>(), -1);
  }
  if (!scale_k.is_array() || scale_k.size() != 3) {
    return "?";
  }
  std::string text = "[";
  for (std::size_t i = 0; i < 3; ++i) {
    if (!scale_k[i].is_number()) {
      return "?";
    }
    text += (i == 0 ? "" : ", ") + num(scale_k[i].get<double>(), -1);
  }
  return text + "]";
}

void print_status(const json& reply, std::ostream& out) {
  const json& s = reply.at("status");
  print_state(s, out);
  print_loop(s.at("loop"), out);
  print_tracking(s.at("tracking_error"), out);
  print_latency_ik_guard(s, out);
  print_fixture_status(s, out);
  print_buses_and_drives(s, out);
  if (reply.contains("recording")) {
    print_recording_status(reply.at("recording"), out);
  }
  if (reply.contains("log")) {
    print_log_status(reply.at("log"), out);
  }
}

}  // namespace teleop::tools
