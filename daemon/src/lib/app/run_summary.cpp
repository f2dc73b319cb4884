// teleopd's end-of-run lines (see run_summary.hpp), one step per group of lines.
#include "run_summary.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "teleop/core/enum_names.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/daemon/app/tracking_monitor.hpp"
#include "teleop/daemon/config/latency_mode.hpp"
#include "teleop/daemon/exchange/task_limit_text.hpp"

namespace teleop::daemon {
namespace {

/// The error against the hand, then against the filtered master (control accuracy).
void print_tracking_summary(const TrackingStats& tr, double period_us, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "summary: following %.3f s; error vs the hand (raw master, scaled): measured rms "
                "%.4f mm max %.4f mm (%.4f mm after %.0f ms of each engagement), commanded rms "
                "%.4f mm max %.4f mm\n",
                static_cast<double>(tr.samples) * period_us * 1e-6, tr.hand_measured_rms() * 1e3,
                tr.hand_measured_max * 1e3, tr.hand_measured_settled_max * 1e3,
                kTrackingSettleS * 1e3, tr.hand_command_rms() * 1e3, tr.hand_command_max * 1e3);
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: tracking error vs the filtered master (control accuracy): measured rms "
                "%.4f mm max %.4f mm (settled %.4f mm); commanded (vs the predicted reference) "
                "rms %.5f mm max %.5f mm\n",
                tr.measured_rms() * 1e3, tr.measured_max * 1e3, tr.measured_settled_max * 1e3,
                tr.command_rms() * 1e3, tr.command_max * 1e3);
  os << line;
}

/// The servo latency: identified and compensated.
void print_latency_summary(const LatencyStatus& l, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "summary: servo latency identified %.2f ms%s (residual %.2g, %.2f s of motion); "
                "compensated %.2f ms (mode %s, configured %.2f ms)\n",
                l.identified_s * 1e3, l.identified_valid ? "" : " (not valid)", l.residual_rms,
                l.excitation_s, l.compensated_s * 1e3,
                std::string(teleop::to_name(kLatencyModeNames, l.mode)).c_str(),
                l.configured_s * 1e3);
  os << line;
}

/// The loop's timing and the master sample's age at send.
void print_loop_summary(const LoopStats& s, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "summary: loop %llu cycles; wake-up latency p50 %.1f us p99 %.1f us max %.1f us; "
                "compute p50 %.1f us p99 %.1f us max %.1f us; overruns %llu\n",
                static_cast<unsigned long long>(s.cycles), s.wake_latency.p50_us,
                s.wake_latency.p99_us, s.wake_latency.max_us, s.compute.p50_us, s.compute.p99_us,
                s.compute.max_us, static_cast<unsigned long long>(s.overruns));
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: master sample age at send p50 %.1f us p99 %.1f us max %.1f us (%llu "
                "cycles; sample timestamp to the targets leaving for the bus)\n",
                s.sample_age.p50_us, s.sample_age.p99_us, s.sample_age.max_us,
                static_cast<unsigned long long>(s.sample_age_count));
  os << line;
}

/// The load of each bus.
void print_bus_summary(const TeleopApp& app, const DaemonConfig& cfg, std::ostream& os) {
  char line[256];
  os << "summary: bus load";
  for (std::size_t i = 0; i < cfg.can.system.buses.size(); ++i) {
    std::snprintf(line, sizeof(line), " %s %.1f %%", cfg.can.system.buses[i].interface.c_str(),
                  app.bus_load_percent(i));
    os << line;
  }
  os << "\n";
}

/// The motion scale k in use at the end, per axis (mapping.k, set-scale).
void print_scale_summary(const StatusSnapshot& st, std::ostream& os) {
  os << "summary: scale k [" << teleop::format_number(st.scale_k[0]) << ", "
     << teleop::format_number(st.scale_k[1]) << ", " << teleop::format_number(st.scale_k[2])
     << "] (x, y, z; the slave moves 1/k of the master)\n";
}

/// Engagements, faults and limited cycles; what kept the tool tip / the orientation from its
/// demand (tip-first IK), with the last cause.
void print_counter_summary(const TeleopApp& app, std::ostream& os) {
  const AppCounters& c = app.counters();
  os << "summary: engagements " << c.engagements << ", faults " << c.faults << ", limited cycles "
     << c.limited_cycles << ", near-singular cycles " << c.near_singular_cycles
     << ", tip-speed-limited cycles " << c.tip_speed_limited_cycles << ", final state "
     << to_string(app.state()) << "\n";
  for (const auto& [name, t] :
       {std::pair{"tip", app.tip_limit()}, std::pair{"orientation", app.orientation_limit()}}) {
    os << "summary: " << name << " limited in " << t.cycles << " cycles";
    if (t.joint >= 0) {
      os << " (last: " << limit_cause_text(t) << ")";
    }
    os << "\n";
  }
}

/// The fixtures, the contacts and the rendered force.
void print_fixture_summary(const StatusSnapshot& st, const DaemonConfig& cfg, std::ostream& os) {
  const FixtureStatus& f = st.fixtures;
  const HapticStatus& h = st.haptics;
  char line[256];
  std::snprintf(
      line, sizeof(line),
      "summary: fixtures: axis %s, %u regions; in contact %llu cycles, guard acted in "
      "%llu; force %s: max %.3f N (clamp %.2f N, %llu cycles at it), passivity "
      "controller acted in %llu cycles, energy min %.3g mJ\n",
      std::string(teleop::to_name(control::kAxisModeNames, f.axis.mode)).c_str(),
      static_cast<unsigned>(f.region_count), static_cast<unsigned long long>(f.contact_cycles),
      static_cast<unsigned long long>(f.guarded_cycles), h.enabled ? "on" : "off", h.max_force_n,
      cfg.haptics.max_force_n, static_cast<unsigned long long>(h.clamped_cycles),
      static_cast<unsigned long long>(h.passivity_cycles), h.min_energy_j * 1e3);
  os << line;
}

}  // namespace

void print_recording_summary(const RecorderStatus& rs, bool was_recording, bool lossless,
                             std::ostream& os) {
  if (!was_recording &&
      (rs.state == RecordingState::kOff || rs.state == RecordingState::kStopped)) {
    return;
  }
  os << "recording: " << rs.path << " (" << rs.rows_written << " rows, " << rs.dropped
     << " dropped";
  if (lossless) {
    os << ", lossless: the loop waited for the writer " << rs.waits << " times";
  }
  os << ")";
  if (rs.error.empty() && rs.state != RecordingState::kStopped) {
    os << "; " << rs.state_text;  // e.g. "stopped: size cap 1024 MiB reached"
  }
  os << (rs.error.empty() ? "" : "; error: " + rs.error) << "\n";
}

void print_run_summary(const TeleopApp& app, const DaemonConfig& cfg, std::ostream& os) {
  const LoopStats s = app.timing().summary();
  print_tracking_summary(app.tracking(), s.period_us, os);
  print_latency_summary(app.latency(), os);
  print_loop_summary(s, os);
  print_bus_summary(app, cfg, os);
  const StatusSnapshot st = app.status().load();
  print_scale_summary(st, os);
  print_counter_summary(app, os);
  print_fixture_summary(st, cfg, os);
}

void print_watchdog_summary(const WatchdogStats& ws, std::ostream& os) {
  os << "summary: watchdog: " << ws.pets << " pets (" << ws.shutdown_pets
     << " fed during the stop, " << ws.service_pets - ws.shutdown_pets << " during fault resets), "
     << ws.stalls << " stalled checks\n";
}

}  // namespace teleop::daemon
