// The rules of every component TeleopApp builds at start-up, run on the parsed configuration: the
// teleop controller (with its filters, IK and tip speed limiter), the master device, the master
// speed monitor, the drive system, the fixtures and the haptic renderer (config_fixtures.cpp). Each
// component's validate() is the one its constructor throws with. The components name their fields
// as the keys they are read from, so an issue's key is its field under the component's section
// (report_component); the only exceptions are unit conversions, each listed where it is done
// (controller_setup.hpp, kDrivePeriodConversion), and validate()s that take arguments, whose
// issues are reported at the key of each argument (report_arguments). Each lands at its key's
// line and column.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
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

/// True when `field` is `name` or lies inside it ("name[2]", "name.x").
bool within(std::string_view field, std::string_view name) {
  return field.substr(0, name.size()) == name &&
         (field.size() == name.size() || field[name.size()] == '[' || field[name.size()] == '.');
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

/// The teleop controller's rules. TeleopControllerConfig is laid out as the file, so an issue's
/// field is its key, but for the unit conversions of make_controller_config(), the joint limits
/// (the robot model's: the file overrides none) and the step limit (fixed; it only breaks through
/// the loop period).
void validate_controller(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  std::vector<UnitConversion> sources(controller_unit_conversions().begin(),
                                      controller_unit_conversions().end());
  for (const char* limit : {"velocity_limits", "position_min", "position_max"}) {
    sources.push_back({limit, cfg.slave.robot_key()});
  }
  sources.push_back({"max_dt_s", "loop.rate_hz"});
  report_component(ctx, root, "", control::validate(cfg.slave.robot, make_controller_config(cfg)),
                   sources);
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
  report_component(ctx, root, "master", issues);
}

/// The master monitor's speed and angular speed monitors (built by TeleopApp from safety.*). Their
/// validate() takes arguments, not a config: each issue names the argument, reported at the key
/// the daemon passes for it (the window converted ms -> ns, as TeleopApp does).
void validate_speed_monitor(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  const SafetyConfig& s = cfg.safety;
  const auto window_ns = static_cast<std::int64_t>(s.master_speed_window_ms * 1e6);
  report_arguments(ctx, root,
                   control::MasterSpeedMonitor::validate(window_ns, s.max_master_speed_m_s),
                   {{"window_ns", "safety.master_speed_window_ms"},
                    {"limit_m_s", "safety.max_master_speed_m_s"}});
  report_arguments(
      ctx, root,
      control::MasterAngularSpeedMonitor::validate(window_ns, s.max_master_angular_speed_rad_s),
      {{"window_ns", "safety.master_speed_window_ms"},
       {"limit_rad_s", "safety.max_master_angular_speed_rad_s"}});
}

/// The drive system's rules: its fields are the keys under `can` (can.system is the
/// hal::canopen::DriveSystemConfig the keys are read into), but for the cycle period the loader
/// converts from loop.rate_hz. The joint limits it checks the counts against are the robot's.
void validate_drive_system(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  report_component(ctx, root, "can", hal::canopen::validate(cfg.can.system),
                   kDrivePeriodConversion);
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

void report_component(ConfigContext& ctx, const YAML::Node& root, std::string_view section,
                      const std::vector<teleop::FieldIssue>& issues,
                      std::span<const UnitConversion> converted, bool skip_duplicate) {
  for (const teleop::FieldIssue& issue : issues) {
    std::string key = section.empty() ? issue.field : std::string(section) + "." + issue.field;
    for (const UnitConversion& c : converted) {
      if (within(issue.field, c.field)) {
        key = c.key;
        break;
      }
    }
    report_at_key(ctx, root, key, issue.message, skip_duplicate);
  }
}

void report_arguments(ConfigContext& ctx, const YAML::Node& root,
                      const std::vector<teleop::FieldIssue>& issues,
                      std::initializer_list<ArgumentKey> arguments) {
  for (const teleop::FieldIssue& issue : issues) {
    std::string key;
    for (const ArgumentKey& a : arguments) {
      if (within(issue.field, a.argument)) {
        key = a.key;
        break;
      }
    }
    if (key.empty() && arguments.size() > 0) {
      const std::string_view first = arguments.begin()->key;
      key = first.substr(0, first.find('.'));
    }
    report_at_key(ctx, root, key, issue.message);
  }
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
