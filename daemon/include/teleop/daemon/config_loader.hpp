#pragma once
// Loading and validating the teleopd YAML configuration. Bad input never crashes: every problem is
// collected and thrown together as a ConfigError (key path, line:column, bad value, what is
// allowed).
#include <string>

#include "teleop/daemon/config.hpp"
#include "teleop/daemon/config_error.hpp"

namespace teleop::daemon {

/// Loads `path`, parses every section, loads the robot model and validates cross-field rules.
/// Throws ConfigError listing every issue.
DaemonConfig load_config(const std::string& path);

/// Same from text; `name` is used in messages, `base_dir` resolves relative paths (robot files).
DaemonConfig parse_config(const std::string& text, const std::string& name,
                          const std::string& base_dir);

/// Loads a robot model file (the format of config/robots/*.yaml). Throws ConfigError.
control::ChainDescription load_robot_model(const std::string& path);

/// The configuration file used when --config is not given: the installed one when it exists,
/// else config/teleopd.yaml of the source tree.
std::string default_config_path();

}  // namespace teleop::daemon
