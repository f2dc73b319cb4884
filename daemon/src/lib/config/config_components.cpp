// The rules of every component TeleopApp builds at start-up, run on the parsed configuration: the
// teleop controller (with its filters, IK and tip speed limiter), the master device, the master
// speed monitor, the drive system, the fixtures and the haptic renderer (config_fixtures.cpp). Each
// component's validate() is the one its constructor throws with; here each issue's field (relative
// to the component's config) is mapped to the YAML key it comes from and reported at that key's
// line and column.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "config_sections.hpp"
#include "teleop/control/master_angular_speed_monitor.hpp"
#include "teleop/control/master_speed_monitor.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/daemon/config/controller_setup.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/master/generated_master.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/master_factory.hpp"
#include "teleop/hal/master/mock_master.hpp"
#include "teleop/hal/master/replay_master.hpp"

namespace teleop::daemon::detail {
namespace {

/// A component field (or field prefix) and the YAML key path it is read from.
struct Rename {
  std::string field;  ///< field, e.g. "scale" (matches "scale" and "scale[1]")
  std::string key;    ///< YAML path, e.g. "mapping.k"
  bool keep_suffix;   ///< append what follows the field ("[1]", ".x"); false: the key is a scalar
};

/// The YAML path of `field` by the first matching rename; `fallback` when none matches.
std::string rename(const std::string& field, const std::vector<Rename>& table,
                   const std::string& fallback) {
  for (const Rename& r : table) {
    if (field.compare(0, r.field.size(), r.field) != 0) {
      continue;
    }
    const std::string rest = field.substr(r.field.size());
    if (!rest.empty() && rest[0] != '[' && rest[0] != '.') {
      continue;  // "kp" must not match "kpx"
    }
    return r.keep_suffix ? r.key + rest : r.key;
  }
  return fallback;
}

/// Splits "a.b[2].c" into keys and indices and walks `root`: the deepest node that exists (so a
/// key left at its default is reported at its section) and the path up to a scalar that an index
/// would go into (k: 2 for "mapping.k[1]" is reported as "mapping.k").
struct Located {
  YAML::Node node;
  std::string path;
};

Located locate(const YAML::Node& root, const std::string& path) {
  Located out{root, path};
  YAML::Node cur;
  cur.reset(root);
  std::size_t pos = 0;
  while (pos < path.size()) {
    const bool index = path[pos] == '[';
    const std::size_t start = index ? pos + 1 : pos;
    const std::size_t end = index ? path.find(']', start) : path.find_first_of(".[", start);
    const std::string token =
        path.substr(start, (end == std::string::npos ? path.size() : end) - start);
    const std::size_t next = end == std::string::npos ? path.size() : end + (index ? 1 : 0);
    YAML::Node child(YAML::NodeType::Undefined);
    if (index) {
      if (!cur.IsSequence()) {
        if (cur.IsScalar()) {
          out.path = path.substr(0, pos);
        }
        break;
      }
      const std::size_t i = std::stoul(token);
      if (i < cur.size()) {
        child.reset(cur[i]);
      }
    } else if (cur.IsMap()) {
      const YAML::Node& const_cur = cur;
      const YAML::Node found = const_cur[token];
      if (found.IsDefined()) {
        child.reset(found);
      }
    }
    if (!child.IsDefined()) {
      break;
    }
    cur.reset(child);
    out.node.reset(cur);
    pos = next < path.size() && path[next] == '.' ? next + 1 : next;
  }
  return out;
}

void report(ConfigContext& ctx, const YAML::Node& root, const std::string& key,
            const std::string& message) {
  report_at_key(ctx, root, key, message);
}

/// Where the FilterConfig fields of `side` ("master", "slave") come from.
void add_filter_renames(std::vector<Rename>& table, const std::string& side) {
  const std::string f = side + "_filter.";
  const std::string k = "filters." + side + ".";
  table.push_back({f + "moving_average_order", k + "order", false});
  table.push_back({f + "butterworth_cutoff_hz", k + "cutoff_hz", false});
  table.push_back({f + "sample_rate_hz", "loop.rate_hz", false});
  table.push_back({f + "one_euro_min_cutoff_hz", k + "min_cutoff_hz", false});
  table.push_back({f + "one_euro_beta", k + "beta", false});
  table.push_back({f + "one_euro_d_cutoff_hz", k + "derivative_cutoff_hz", false});
  table.push_back({f + "tremor.tremor_band_min_hz", k + "band_min_hz", false});
  table.push_back({f + "tremor.tremor_band_max_hz", k + "band_max_hz", false});
  table.push_back({f + "tremor.tremor_amplitude_m", k + "tremor_amplitude_m", false});
  table.push_back({f + "tremor.tremor_adapt_s", k + "adapt_s", false});
  table.push_back({f + "tremor.tremor_drift_hz_s", k + "frequency_drift_hz_s", false});
  table.push_back({f + "tremor.voluntary_bandwidth_hz", k + "voluntary_bandwidth_hz", false});
  table.push_back({f + "tremor.jerk_time_s", k + "jerk_time_s", false});
  table.push_back({f + "tremor.noise_m", k + "noise_m", false});
  table.push_back({f + "tremor.tremor_envelope_attack_s", k + "envelope_attack_s", false});
  table.push_back({f + "tremor.envelope_jerk_m_s3", k + "envelope_jerk_m_s3", false});
}

void validate_controller(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  const std::string robot = cfg.slave.robot_source == "inline" ? "slave.robot" : "slave.robot_file";
  std::vector<Rename> table{
      {"nominal_period_s", "loop.rate_hz", false},
      {"max_dt_s", "loop.rate_hz", false},
      {"scale", "mapping.k", true},
      {"workspace_min", "slave.workspace.min_m", true},
      {"workspace_max", "slave.workspace.max_m", true},
      {"registration", "mapping.registration_rpy_deg", false},
      {"kp", "mapping.kp", false},
      {"kd", "mapping.kd", false},
      {"orientation_gain", "mapping.orientation_gain_per_s", false},
      {"ik_damping_max", "slave.ik.damping_max_m", false},
      {"manipulability_threshold", "slave.ik.manipulability_threshold", false},
      {"singular_value_threshold", "slave.ik.singular_value_threshold", false},
      {"orientation_weight", "slave.ik.orientation_weight", false},
      {"max_increment", "slave.ik.max_increment", false},
      {"max_tip_speed_m_s", "safety.max_tip_speed_m_s", false},
      {"latency_compensation.latency_s", "mapping.latency_compensation.latency_ms", false},
      {"latency_compensation.max_horizon_s", "mapping.latency_compensation.max_horizon_ms", false},
      {"latency_compensation.min_speed_m_s", "mapping.latency_compensation.min_speed_m_s", false},
      {"latency_compensation.ramp_s", "mapping.latency_compensation.ramp_in_ms", false},
      {"latency_compensation.max_offset_m", "mapping.latency_compensation.max_offset_m", false},
      {"fixtures", "fixtures", true},  // the controller's fixture set: keys under `fixtures:`
      {"velocity_limits", robot, false},
      {"position_min", robot, false},
      {"position_max", robot, false},
  };
  add_filter_renames(table, "master");
  add_filter_renames(table, "slave");
  const std::vector<teleop::FieldIssue> issues =
      control::validate(cfg.slave.robot, make_controller_config(cfg));
  for (const teleop::FieldIssue& issue : issues) {
    report(ctx, root, rename(issue.field, table, "mapping"), issue.message);
  }
}

/// A generated master's `drive` against the clock it will run on: sim_clock needs --sim-time.
void check_producer_drive(std::vector<teleop::FieldIssue>& issues, const std::string& field,
                          hal::ProducerDrive drive, const LoadOptions& options) {
  if (drive == hal::ProducerDrive::kSimClock && !options.sim_time) {
    issues.push_back(
        {field,
         "'sim_clock' is stepped by the simulated clock: run teleopd with --sim-time "
         "(--check-config --sim-time to check it so), or use auto, thread or stepped"});
  }
}

/// The master device's rules: the mock's (rate, stale age, motion, reach); for replay those of
/// the generated master base and the recording itself (read and parsed as start-up does); for
/// OpenHaptics that this teleopd was built with the SDK. Fields are paths in MasterConfig, under
/// the YAML section `master`.
void validate_master(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg,
                     const LoadOptions& options) {
  const hal::MasterConfig& m = cfg.master.hal;
  std::vector<teleop::FieldIssue> issues;
  switch (m.backend) {
    case hal::MasterBackend::kMock:
      issues = hal::MockMaster::validate(m);
      check_producer_drive(issues, "mock.drive", m.mock.drive, options);
      break;
    case hal::MasterBackend::kReplay:
      issues = hal::GeneratedMaster::validate(m.rate_hz, m.stale_age_ms);
      check_producer_drive(issues, "replay.drive", m.replay.drive, options);
      try {
        (void)hal::load_replay_file(m.replay.path);
      } catch (const hal::MasterError& e) {
        issues.push_back({"replay.path", e.what()});
      }
      break;
    case hal::MasterBackend::kOpenHaptics:
      if (!hal::openhaptics_backend_available()) {
        issues.push_back({"backend", hal::openhaptics_unavailable_message()});
      }
      break;  // the device's own checks run when it is opened
  }
  for (const teleop::FieldIssue& issue : issues) {
    report(ctx, root, "master." + issue.field, issue.message);
  }
}

/// The master monitor's speed and angular speed monitors (built by TeleopApp from safety.*).
void validate_speed_monitor(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  const std::vector<Rename> table{
      {"window_ns", "safety.master_speed_window_ms", false},
      {"limit_m_s", "safety.max_master_speed_m_s", false},
  };
  for (const teleop::FieldIssue& issue : control::MasterSpeedMonitor::validate(
           static_cast<std::int64_t>(cfg.safety.master_speed_window_ms * 1e6),
           cfg.safety.max_master_speed_m_s)) {
    report(ctx, root, rename(issue.field, table, "safety"), issue.message);
  }
  const std::vector<Rename> angular{
      {"window_ns", "safety.master_speed_window_ms", false},
      {"limit_rad_s", "safety.max_master_angular_speed_rad_s", false},
  };
  for (const teleop::FieldIssue& issue : control::MasterAngularSpeedMonitor::validate(
           static_cast<std::int64_t>(cfg.safety.master_speed_window_ms * 1e6),
           cfg.safety.max_master_angular_speed_rad_s)) {
    report(ctx, root, rename(issue.field, angular, "safety"), issue.message);
  }
}

/// The drive system's rules; fields of DriveSystemConfig are keys under `can` except the cycle
/// period (from loop.rate_hz), the per-bus budget ceiling (a fraction of budget_ceiling_percent)
/// and the position limits (from the robot's joint limits, reported at the drive).
void validate_drive_system(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  for (const teleop::FieldIssue& issue : hal::canopen::validate(cfg.can.system)) {
    std::string key = issue.field == "cycle_period_s" ? "loop.rate_hz" : "can." + issue.field;
    auto ends_with = [&](const std::string& tail) {
      return key.size() >= tail.size() &&
             key.compare(key.size() - tail.size(), tail.size(), tail) == 0;
    };
    if (ends_with(".budget_ceiling")) {
      key += "_percent";
    } else if (ends_with(".min_position") || ends_with(".max_position")) {
      key.resize(key.rfind('.'));
    }
    report(ctx, root, key, issue.message);
  }
}

}  // namespace

void report_at_key(ConfigContext& ctx, const YAML::Node& root, const std::string& key,
                   const std::string& message, bool skip_duplicate) {
  const Located at = locate(root, key);
  if (skip_duplicate) {
    for (const ConfigIssue& issue : ctx.issues()) {
      if (issue.path == at.path && issue.message == message) {
        return;
      }
    }
  }
  ctx.error(at.node, at.path, message);
}

void validate_components(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg,
                         const LoadOptions& options) {
  validate_controller(ctx, root, cfg);
  validate_master(ctx, root, cfg, options);
  validate_speed_monitor(ctx, root, cfg);
  validate_drive_system(ctx, root, cfg);
  validate_fixture_components(ctx, root, cfg);
}

}  // namespace teleop::daemon::detail
