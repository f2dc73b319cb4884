// Cross-field rules: drives against buses and the robot, emulation against bus backends, time
// thresholds against each other, then the components' own rules (config_components.cpp) and the
// bus budget.
#include <set>

#include "config_sections.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"

namespace teleop::daemon::detail {
namespace {

/// Node at a path of keys and indices (undefined when absent), for positions in messages.
YAML::Node at(const YAML::Node& root, std::initializer_list<const char*> keys) {
  YAML::Node n;
  n.reset(root);
  for (const char* k : keys) {
    if (!n.IsDefined() || !n.IsMap()) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    const YAML::Node& cn = n;
    YAML::Node next = cn[k];
    if (!next.IsDefined()) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    n.reset(next);
  }
  return n;
}

YAML::Node element(const YAML::Node& seq, std::size_t i) {
  if (!seq.IsSequence() || i >= seq.size()) {
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return seq[i];
}

void validate_drives(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  const auto& sys = cfg.can.system;
  const YAML::Node drives_node = at(root, {"can", "drives"});
  const YAML::Node buses_node = at(root, {"can", "buses"});
  if (sys.drives.size() != static_cast<std::size_t>(teleop::kSlaveJoints)) {
    ctx.error(drives_node, "can.drives",
              "a list of " + std::to_string(sys.drives.size()) +
                  " drives; allowed: exactly 6, one per joint of the slave");
  }
  std::set<std::string> bus_names;
  std::set<std::string> interfaces;
  for (std::size_t i = 0; i < sys.buses.size(); ++i) {
    const std::string p = "can.buses[" + std::to_string(i) + "]";
    if (!bus_names.insert(sys.buses[i].name).second) {
      ctx.error(at(element(buses_node, i), {"name"}), p + ".name",
                "bus name '" + sys.buses[i].name + "' is used twice; allowed: unique names");
    }
    if (!interfaces.insert(sys.buses[i].interface).second) {
      ctx.error(at(element(buses_node, i), {"interface"}), p + ".interface",
                "interface '" + sys.buses[i].interface +
                    "' is used by two buses; allowed: one bus per interface");
    }
    const bool memory = cfg.can.bus_backends.at(i) == hal::CanBackend::kMemory;
    if (memory && !cfg.can.emulation.enabled) {
      ctx.error(at(element(buses_node, i), {"backend"}), p + ".backend",
                "'memory' bus without emulated drives: nothing would answer; set "
                "can.emulation.enabled: true or use backend: socketcan");
    }
    if (!memory && cfg.can.emulation.enabled) {
      ctx.error(at(element(buses_node, i), {"backend"}), p + ".backend",
                "can.emulation runs the drives in-process on 'memory' buses only; for a drivesim "
                "process on " +
                    sys.buses[i].interface + " set can.emulation.enabled: false");
    }
  }
  std::set<std::pair<std::string, int>> nodes;
  std::set<int> joints;
  for (std::size_t i = 0; i < sys.drives.size(); ++i) {
    const auto& d = sys.drives[i];
    const std::string p = "can.drives[" + std::to_string(i) + "]";
    const YAML::Node dn = element(drives_node, i);
    if (bus_names.count(d.bus) == 0) {
      std::string names;
      for (const auto& b : sys.buses) {
        names += (names.empty() ? "" : ", ") + b.name;
      }
      ctx.error(at(dn, {"bus"}), p + ".bus",
                "'" + d.bus + "' is not a configured bus; allowed: " + names);
    }
    if (!nodes.insert({d.bus, d.node_id}).second) {
      ctx.error(at(dn, {"node_id"}), p + ".node_id",
                "node id " + std::to_string(d.node_id) + " is used twice on bus '" + d.bus +
                    "'; allowed: unique node ids per bus");
    }
    if (d.node_id == sys.master_node_id) {
      ctx.error(at(dn, {"node_id"}), p + ".node_id",
                "node id " + std::to_string(d.node_id) +
                    " is the master's own heartbeat id (can.master_node_id)");
    }
    if (!joints.insert(d.joint).second) {
      ctx.error(at(dn, {"joint"}), p + ".joint",
                "joint " + std::to_string(d.joint) + " has two drives; allowed: one per joint");
    }
  }
  if (sys.heartbeat_timeout_ms <= sys.drive_heartbeat_ms) {
    ctx.error(at(root, {"can", "heartbeat_timeout_ms"}), "can.heartbeat_timeout_ms",
              "'" + std::to_string(sys.heartbeat_timeout_ms) +
                  "' is not allowed; allowed: > can.drive_heartbeat_ms (" +
                  std::to_string(sys.drive_heartbeat_ms) + ")");
  }
}

void validate_slave(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg) {
  const auto& robot = cfg.slave.robot;
  const char* robot_key = cfg.slave.robot_file.empty() ? "robot" : "robot_file";
  try {
    control::validate(robot);
  } catch (const control::ParameterError& e) {
    ctx.error(at(root, {"slave", robot_key}), cfg.slave.robot_key(),
              std::string("robot model is not usable: ") + e.what());
    return;
  }
  const YAML::Node home = at(root, {"slave", "home"});
  for (std::size_t i = 0; i < robot.joints.size() && i < cfg.slave.home.size(); ++i) {
    const double h = cfg.slave.home.at(i);
    if (h < robot.joints[i].min || h > robot.joints[i].max) {
      ctx.error(element(home, i), "slave.home[" + std::to_string(i) + "]",
                "'" + format_number(h) + "' is outside joint " + std::to_string(i + 1) +
                    "'s limits; allowed: " + format_number(robot.joints[i].min) + ".." +
                    format_number(robot.joints[i].max));
    }
  }
  for (int a = 0; a < 3; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    if (cfg.slave.workspace.min_m.at(ai) >= cfg.slave.workspace.max_m.at(ai)) {
      ctx.error(at(root, {"slave", "workspace", "min_m"}), "slave.workspace",
                "min_m must be below max_m on every axis (axis " + std::to_string(a) + ": " +
                    format_number(cfg.slave.workspace.min_m.at(ai)) +
                    " >= " + format_number(cfg.slave.workspace.max_m.at(ai)) + ")");
    }
  }
}

}  // namespace

void validate(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg,
              const LoadOptions& options) {
  validate_slave(ctx, root, cfg);
  validate_drives(ctx, root, cfg);
  if (cfg.master.stale_fault_ms < cfg.master.hal.stale_age_ms) {
    ctx.error(at(root, {"master", "stale_fault_ms"}), "master.stale_fault_ms",
              "'" + format_number(cfg.master.stale_fault_ms) + "' is not allowed; allowed: >= " +
                  "master.stale_age_ms (" + format_number(cfg.master.hal.stale_age_ms) + ")");
  }
  const LatencyCompensationSection& lc = cfg.mapping.latency_compensation;
  if (lc.latency_ms > lc.max_horizon_ms) {
    ctx.error(at(root, {"mapping", "latency_compensation", "latency_ms"}),
              "mapping.latency_compensation.latency_ms",
              "'" + format_number(lc.latency_ms) +
                  "' is not allowed; allowed: <= mapping.latency_compensation.max_horizon_ms (" +
                  format_number(lc.max_horizon_ms) + ")");
  }
  if (!ctx.issues().empty()) {
    return;
  }
  // What start-up would refuse: the constructors' own rules, reported against the keys.
  validate_components(ctx, root, cfg, options);
  if (!ctx.issues().empty()) {
    return;
  }
  const hal::canopen::BudgetReport budget = hal::canopen::compute_bus_budget(cfg.can.system);
  if (!budget.ok) {
    ctx.error(at(root, {"can", "buses"}), "can.buses", "bus budget exceeded:\n" + budget.message);
  }
}

}  // namespace teleop::daemon::detail
