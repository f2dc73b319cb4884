// Loading: bounded file -> one YAML document (config_yaml.cpp) -> sections -> cross-field
// validation.
#include "teleop/daemon/config/config_loader.hpp"

#include <filesystem>
#include <vector>

#include "config_reader.hpp"
#include "config_sections.hpp"
#include "config_yaml.hpp"
#include "teleop/hal/io/bounded_file.hpp"

namespace teleop::daemon {
namespace {

/// Reads a bounded regular file; a ConfigError naming the file, the problem and the limit.
std::string read_file(const std::string& path, std::size_t max_bytes) {
  try {
    return hal::read_bounded_file(path, max_bytes);
  } catch (const hal::FileReadError& e) {
    throw ConfigError({ConfigIssue{path, 0, 0, "", e.reason()}});
  }
}

}  // namespace

DaemonConfig parse_config(const std::string& text, const std::string& name,
                          const std::string& base_dir, const LoadOptions& options) {
  const YAML::Node root = detail::load_yaml_document(text, name);
  detail::ConfigContext ctx(name);
  DaemonConfig cfg;
  cfg.source_file = name;
  if (!root.IsMap()) {
    ctx.error(root, "<top level>",
              "expected a map of sections (loop, master, filters, mapping, slave, can, ...), got " +
                  detail::describe_value(root));
    throw ConfigError(ctx.take_issues());
  }
  detail::MapReader top(ctx, root, "");
  auto section = [&](const char* key, bool required, auto&& parse) {
    if (!top.has(key)) {
      if (required) {
        top.missing(key);
      }
      return;
    }
    detail::MapReader r(ctx, top.child(key), key);
    if (r.valid()) {
      parse(r);
    }
  };
  section("loop", false, [&](detail::MapReader& r) { detail::parse_loop(r, cfg.loop); });
  section("master", true, [&](detail::MapReader& r) { detail::parse_master(r, cfg.master); });
  section("filters", false, [&](detail::MapReader& r) {
    if (r.has("master")) {
      detail::MapReader m(ctx, r.child("master"), r.path_of("master"));
      detail::parse_filter(m, cfg.filters.master);
    }
    if (r.has("slave")) {
      detail::MapReader s(ctx, r.child("slave"), r.path_of("slave"));
      detail::parse_filter(s, cfg.filters.slave);
    }
    r.finish();
  });
  section("mapping", false, [&](detail::MapReader& r) { detail::parse_mapping(r, cfg.mapping); });
  section("slave", true,
          [&](detail::MapReader& r) { detail::parse_slave(r, cfg.slave, base_dir); });
  section("can", true, [&](detail::MapReader& r) { detail::parse_can(r, cfg.can); });
  section("safety", false, [&](detail::MapReader& r) { detail::parse_safety(r, cfg.safety); });
  section("fixtures", false,
          [&](detail::MapReader& r) { detail::parse_fixtures(r, cfg.fixtures); });
  section("haptics", false, [&](detail::MapReader& r) { detail::parse_haptics(r, cfg.haptics); });
  section("logging", false, [&](detail::MapReader& r) { detail::parse_logging(r, cfg.logging); });
  section("recording", false,
          [&](detail::MapReader& r) { detail::parse_recording(r, cfg.recording); });
  section("control_socket", false,
          [&](detail::MapReader& r) { detail::parse_control_socket(r, cfg.control_socket); });
  top.finish();
  // Derived values: the drive layer runs at the loop period; joint limits come from the robot.
  cfg.can.system.cycle_period_s = cfg.loop.period_s();  // detail::kDrivePeriodConversion
  for (auto& d : cfg.can.system.drives) {
    if (d.joint >= 0 && static_cast<std::size_t>(d.joint) < cfg.slave.robot.joints.size()) {
      const control::DhJoint& j = cfg.slave.robot.joints[static_cast<std::size_t>(d.joint)];
      d.min_position = j.min;
      d.max_position = j.max;
      d.prismatic = j.type == control::JointType::kPrismatic;
    }
  }
  if (ctx.issues().empty()) {
    detail::validate(ctx, root, cfg, options);
  }
  if (!ctx.issues().empty()) {
    throw ConfigError(ctx.take_issues());
  }
  return cfg;
}

DaemonConfig load_config(const std::string& path, const LoadOptions& options) {
  const std::string text = read_file(path, kMaxConfigFileBytes);
  const std::string base = std::filesystem::path(path).parent_path().string();
  return parse_config(text, path, base.empty() ? "." : base, options);
}

control::ChainDescription parse_robot_model(const std::string& text, const std::string& name) {
  const YAML::Node root = detail::load_yaml_document(text, name);
  detail::ConfigContext ctx(name);
  control::ChainDescription robot;
  detail::MapReader r(ctx, root, "");
  if (!root.IsMap()) {
    ctx.error(root, "<top level>", "expected a robot model map (name, joints, ...)");
  } else {
    detail::parse_robot(r, robot);
  }
  if (!ctx.issues().empty()) {
    throw ConfigError(ctx.take_issues());
  }
  return robot;
}

control::ChainDescription load_robot_model(const std::string& path) {
  return parse_robot_model(read_file(path, kMaxRobotFileBytes), path);
}

std::string default_config_path() {
  std::error_code ec;
  // The documented place first, then where this build's `cmake --install` puts it.
  std::vector<std::string> candidates{"/etc/teleopd/teleopd.yaml"};
#ifdef TELEOP_SYSCONF_DIR
  candidates.push_back(std::string(TELEOP_SYSCONF_DIR) + "/teleopd/teleopd.yaml");
#endif
  for (const std::string& c : candidates) {
    if (std::filesystem::exists(c, ec)) {
      return c;
    }
  }
#ifdef TELEOP_SOURCE_DIR
  return std::string(TELEOP_SOURCE_DIR) + "/config/teleopd.yaml";
#else
  return "config/teleopd.yaml";
#endif
}

}  // namespace teleop::daemon
