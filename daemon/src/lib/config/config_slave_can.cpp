// Parsers for slave (robot model), can, safety, logging, recording and control_socket.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "config_sections.hpp"
#include "teleop/control/config_names.hpp"
#include "teleop/daemon/config/config_loader.hpp"

namespace teleop::daemon::detail {
namespace {

std::string index_path(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

/// Resolves a robot file: as given when absolute, else next to the config file, else in the
/// installed data directory (/usr/share/teleopd), else in the source tree's config/.
std::string resolve_robot_file(const std::string& file, const std::string& base_dir) {
  namespace fs = std::filesystem;
  const fs::path p(file);
  if (p.is_absolute()) {
    return file;
  }
  const fs::path next_to_config = fs::path(base_dir) / p;
  std::error_code ec;
  if (fs::exists(next_to_config, ec)) {
    return next_to_config.string();
  }
#ifdef TELEOP_DATA_DIR
  const fs::path installed = fs::path(TELEOP_DATA_DIR) / p;
  if (fs::exists(installed, ec)) {
    return installed.string();
  }
#endif
#ifdef TELEOP_SOURCE_DIR
  const fs::path source_tree = fs::path(TELEOP_SOURCE_DIR) / "config" / p;
  if (fs::exists(source_tree, ec)) {
    return source_tree.string();
  }
#endif
  return next_to_config.string();
}

}  // namespace

namespace {

/// Reads an optional rigid transform {xyz_m: [x,y,z], rpy_rad: [roll,pitch,yaw]} (URDF order).
void parse_transform(MapReader& parent, const char* key, teleop::Isometry3& out) {
  if (!parent.has(key)) {
    return;
  }
  MapReader t(parent.ctx(), parent.child(key), parent.path_of(key));
  std::array<double, 3> p{0.0, 0.0, 0.0};
  std::array<double, 3> rpy{0.0, 0.0, 0.0};
  t.read("xyz_m", p, between(-5.0, 5.0));
  t.read("rpy_rad", rpy, between(-7.0, 7.0));
  t.finish();
  out = control::transform_from_xyz_rpy(teleop::Vector3(p[0], p[1], p[2]),
                                        teleop::Vector3(rpy[0], rpy[1], rpy[2]));
}

}  // namespace

void parse_robot(MapReader& r, control::ChainDescription& out) {
  r.read("name", out.name, true);
  static constexpr teleop::EnumNames<int, 1> kConventions{{{0, "standard_dh"}}};
  int convention = 0;
  r.read_enum("convention", convention, kConventions);
  parse_transform(r, "base", out.base);
  parse_transform(r, "tool", out.tool);
  out.joints.clear();
  const std::vector<YAML::Node> joints = read_sequence(r, "joints", true);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    MapReader j(r.ctx(), joints[i], index_path(r.path_of("joints"), i));
    control::DhJoint jc;
    j.read_enum("type", jc.type, control::kJointTypeNames, true);
    j.read("a_m", jc.a_m, between(-5.0, 5.0), true);
    j.read("alpha_rad", jc.alpha_rad, between(-7.0, 7.0), true);
    j.read("d_m", jc.d_m, between(-5.0, 5.0), true);
    j.read("theta_offset_rad", jc.theta_offset_rad, between(-7.0, 7.0));
    j.read("min", jc.min, between(-10.0, 10.0), true);
    j.read("max", jc.max, between(-10.0, 10.0), true);
    j.read("max_velocity", jc.max_velocity, Range{0.0, 100.0, true}, true);
    j.finish();
    if (jc.min >= jc.max) {
      r.ctx().error(joints[i], index_path(r.path_of("joints"), i),
                    "min must be below max (got " + std::to_string(jc.min) +
                        " >= " + std::to_string(jc.max) + ")");
    }
    out.joints.push_back(jc);
  }
  if (!joints.empty() && joints.size() != static_cast<std::size_t>(teleop::kSlaveJoints)) {
    r.ctx().error(r.child("joints"), r.path_of("joints"),
                  "a list of " + std::to_string(joints.size()) +
                      " joints; allowed: exactly 6 (the slave is a 6-DOF arm)");
  }
  r.finish();
}

void parse_slave(MapReader& r, SlaveConfig& out, const std::string& base_dir) {
  const bool has_file = r.has("robot_file");
  const bool has_inline = r.has("robot");
  if (has_file && has_inline) {
    r.ctx().error(r.child("robot"), r.path_of("robot"),
                  "give either 'robot_file' or an inline 'robot', not both");
  } else if (!has_file && !has_inline) {
    r.ctx().error(r.node(), r.path_of("robot_file"),
                  "required key is missing: give 'robot_file' (e.g. robots/puma560.yaml) or an "
                  "inline 'robot'");
  } else if (has_file) {
    std::string file;
    if (r.read("robot_file", file, true)) {
      const std::string resolved = resolve_robot_file(file, base_dir);
      try {
        out.robot = load_robot_model(resolved);
        out.robot_file = resolved;
      } catch (const ConfigError& e) {
        // Point at the key, and carry the robot file's own messages.
        r.ctx().error(r.child("robot_file"), r.path_of("robot_file"),
                      "robot file '" + resolved + "' is not usable:");
        for (const ConfigIssue& issue : e.issues()) {
          r.ctx().add(ConfigIssue{"", 0, 0, "", "  " + issue.to_string()});
        }
      }
    }
  } else {
    MapReader m(r.ctx(), r.child("robot"), r.path_of("robot"));
    parse_robot(m, out.robot);
    out.robot_file.clear();
  }
  const YAML::Node home = r.child("home");
  if (home.IsDefined()) {
    if (!home.IsSequence() || home.size() != 6) {
      r.ctx().error(home, r.path_of("home"),
                    describe_value(home) + " is not a list of 6 joint positions [rad or m]");
    } else {
      for (std::size_t i = 0; i < 6; ++i) {
        double v = 0.0;
        bool ok = home[i].IsScalar();
        if (ok) {
          try {
            v = home[i].as<double>();
          } catch (const YAML::Exception&) {
            ok = false;
          }
        }
        if (!ok || !std::isfinite(v)) {
          r.ctx().error(home[i], index_path(r.path_of("home"), i),
                        describe_value(home[i]) + " is not a number");
          continue;
        }
        out.home.at(i) = v;
      }
    }
  }
  r.read_enum("feedback", out.feedback, control::kFeedbackSourceNames);
  if (r.has("workspace")) {
    MapReader w(r.ctx(), r.child("workspace"), r.path_of("workspace"));
    w.read("min_m", out.workspace.min_m, {}, true);
    w.read("max_m", out.workspace.max_m, {}, true);
    w.finish();
  }
  if (r.has("ik")) {
    MapReader ik(r.ctx(), r.child("ik"), r.path_of("ik"));
    ik.read("damping_max_m", out.ik.damping_max_m);
    ik.read("manipulability_threshold", out.ik.manipulability_threshold);
    ik.read("max_increment", out.ik.max_increment);
    ik.read_enum("priority", out.ik.priority, control::kIkPriorityNames);
    ik.read("singular_value_threshold", out.ik.singular_value_threshold);
    ik.read("orientation_weight", out.ik.orientation_weight);
    ik.finish();
  }
  r.finish();
}

void parse_can(MapReader& r, CanConfig& out) {
  hal::canopen::DriveSystemConfig& sys = out.system;
  sys.buses.clear();
  out.bus_backends.clear();
  r.read("budget_ceiling_percent", out.budget_ceiling_percent);
  const std::vector<YAML::Node> buses = read_sequence(r, "buses", true);
  for (std::size_t i = 0; i < buses.size(); ++i) {
    MapReader b(r.ctx(), buses[i], index_path(r.path_of("buses"), i));
    hal::canopen::BusConfig bc;
    hal::CanBackend backend = hal::CanBackend::kMemory;
    b.read("name", bc.name, true);
    b.read("interface", bc.interface, true);
    b.read_enum("backend", backend, hal::kCanBackendNames, true);
    b.read("bitrate_bps", bc.bitrate_bps);
    b.read("sync", bc.sync);
    b.read("feedback_every_n_sync", bc.feedback_every_n_sync);
    b.read("fd", bc.fd);
    b.read("fd_data_bitrate_bps", bc.fd_data_bitrate_bps);
    bc.budget_ceiling_percent = out.budget_ceiling_percent;
    b.read("budget_ceiling_percent", bc.budget_ceiling_percent);
    b.finish();
    sys.buses.push_back(bc);
    out.bus_backends.push_back(backend);
  }
  sys.drives.clear();
  const std::vector<YAML::Node> drives = read_sequence(r, "drives", true);
  for (std::size_t i = 0; i < drives.size(); ++i) {
    MapReader d(r.ctx(), drives[i], index_path(r.path_of("drives"), i));
    hal::canopen::DriveConfig dc;
    dc.name = "j" + std::to_string(i + 1);
    dc.joint = static_cast<int>(i);
    int node_id = 1;
    d.read("name", dc.name);
    d.read("joint", dc.joint);
    d.read("bus", dc.bus, true);
    d.read("node_id", node_id, {}, true);
    dc.node_id = static_cast<std::uint8_t>(node_id);
    d.read("counts_per_unit", dc.counts_per_unit, {}, true);
    d.read("sign", dc.sign);
    if (dc.sign == 0) {
      r.ctx().error(d.child("sign"), d.path_of("sign"), "'0' is not allowed; allowed: 1, -1");
    }
    d.read("offset", dc.offset);
    d.read("following_error_window", dc.following_error_window);
    int fe_timeout = dc.following_error_timeout_ms;
    d.read("following_error_timeout_ms", fe_timeout);
    dc.following_error_timeout_ms = static_cast<std::uint16_t>(fe_timeout);
    d.finish();
    sys.drives.push_back(dc);
  }
  auto read_u16 = [&](const char* key, std::uint16_t& field) {
    int v = field;
    if (r.read(key, v)) {
      field = static_cast<std::uint16_t>(v);
    }
  };
  int master_node = sys.master_node_id;
  if (r.read("master_node_id", master_node)) {
    sys.master_node_id = static_cast<std::uint8_t>(master_node);
  }
  read_u16("master_heartbeat_ms", sys.master_heartbeat_ms);
  read_u16("drive_master_timeout_ms", sys.drive_master_timeout_ms);
  read_u16("drive_heartbeat_ms", sys.drive_heartbeat_ms);
  read_u16("heartbeat_timeout_ms", sys.heartbeat_timeout_ms);
  read_u16("sdo_timeout_ms", sys.sdo_timeout_ms);
  read_u16("enable_timeout_ms", sys.enable_timeout_ms);
  read_u16("boot_timeout_ms", sys.boot_timeout_ms);
  r.read("reset_nodes", sys.reset_nodes);
  r.read("control_status_cyclic", sys.control_status_cyclic);
  read_u16("status_event_timer_ms", sys.status_event_timer_ms);
  r.read("tpdo_miss_limit", sys.tpdo_miss_limit);
  if (r.has("emulation")) {
    MapReader e(r.ctx(), r.child("emulation"), r.path_of("emulation"));
    e.read("enabled", out.emulation.enabled);
    control::ServoPlantParams& servo = out.emulation.servo;  // keys: its field names
    e.read("delay_cycles", servo.delay_cycles);
    e.read("lag_time_constant_s", servo.lag_time_constant_s);
    e.read("max_velocity_rad_s", servo.max_velocity_rad_s);
    e.finish();
  }
  r.finish();
}

void parse_safety(MapReader& r, SafetyConfig& out) {
  r.read("max_joint_error_rad", out.max_joint_error_rad);
  r.read("max_master_speed_m_s", out.max_master_speed_m_s);
  r.read("master_speed_window_ms", out.master_speed_window_ms);
  r.read("max_master_angular_speed_rad_s", out.max_master_angular_speed_rad_s);
  r.read("max_tip_speed_m_s", out.max_tip_speed_m_s);
  r.read("max_tracking_error_m", out.max_tracking_error_m);
  r.finish();
}

void parse_logging(MapReader& r, LoggingConfig& out) {
  r.read_enum("level", out.level, kLogLevelNames);
  r.read_enum("target", out.target, kLogSinkNames);
  r.read("rate_limit_per_s", out.rate_limit_per_s);
  r.finish();
}

void parse_recording(MapReader& r, RecordingConfig& out) {
  r.read("enabled", out.enabled);
  r.read("path", out.path);
  r.read("decimation", out.decimation);
  // A byte count past int: read as a number, which must be whole (the key table's range).
  if (double max_bytes = 0.0; r.read("max_bytes", max_bytes)) {
    if (!r.has("max_bytes")) {
      // absent: the default stays
    } else if (max_bytes != std::floor(max_bytes)) {
      r.ctx().error(r.child("max_bytes"), r.path_of("max_bytes"),
                    "'" + r.child("max_bytes").Scalar() +
                        "' is not an integer; allowed: an integer 0..1099511627776 (0 = no cap)");
    } else {
      out.max_bytes = static_cast<std::uint64_t>(max_bytes);
    }
  }
  r.read("max_duration_s", out.max_duration_s);
  if (out.enabled && out.path.empty()) {
    r.ctx().error(r.node(), r.path_of("path"), "recording is enabled but no 'path' is given");
  }
  r.finish();
}

void parse_control_socket(MapReader& r, ControlSocketConfig& out) {
  r.read("enabled", out.enabled);
  r.read("path", out.path);
  // The socket engages the arm and sets k: nobody outside the daemon's user and group may
  // connect, and execute/setuid/setgid/sticky bits mean nothing on a socket (a typo).
  if (r.read("mode", out.mode) && (out.mode & ~0660U) != 0U) {
    std::array<char, 16> text{};
    (void)std::snprintf(text.data(), text.size(), "%#o", out.mode);
    r.ctx().error(r.child("mode"), r.path_of("mode"),
                  std::string("'") + text.data() +
                      "' grants more than read/write to the owner and group; allowed: a mode "
                      "within 0660 (0660, 0640, 0600, ...), no bit for others, no execute, "
                      "setuid, setgid or sticky bit");
  }
  r.read("max_clients", out.max_clients);
  r.read("max_clients_per_peer", out.max_clients_per_peer);
  r.read("ack_timeout_ms", out.ack_timeout_ms);
  r.read("reset_timeout_ms", out.reset_timeout_ms);
  r.read("idle_timeout_ms", out.idle_timeout_ms);
  if (r.read_text_or_empty("operator_group", out.operator_group) && !out.operator_group.empty() &&
      (out.operator_group.size() > 32 ||
       out.operator_group.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789_.-") != std::string::npos ||
       out.operator_group.front() == '-')) {
    r.ctx().error(r.child("operator_group"), r.path_of("operator_group"),
                  "'" + out.operator_group +
                      "' is not a group name; allowed: 1..32 characters from A-Z a-z 0-9 _ . -, "
                      "not starting with '-' (a group in /etc/group, e.g. teleop-operators)");
  }
  r.read("record_while_following", out.record_while_following);
  r.finish();
}

}  // namespace teleop::daemon::detail
