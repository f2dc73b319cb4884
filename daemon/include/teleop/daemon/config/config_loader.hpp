#pragma once
// Loading and validating the teleopd YAML configuration. Bad input never crashes: every problem is
// collected and thrown together as a ConfigError (key path, line:column, bad value, what is
// allowed).
#include <cstddef>
#include <string>

#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/config/config_error.hpp"

namespace teleop::daemon {

/// Largest configuration file [bytes] (the shipped one is about 5 KiB).
inline constexpr std::size_t kMaxConfigFileBytes = 1024UL * 1024UL;
/// Largest robot model file [bytes] (the shipped ones are about 2 KiB).
inline constexpr std::size_t kMaxRobotFileBytes = 1024UL * 1024UL;
/// Deepest nesting of maps and lists in a YAML file (a teleopd file needs 5).
inline constexpr int kMaxYamlDepth = 20;
/// Most values (scalars, maps, lists; an alias counts its anchor each time) in a YAML file.
inline constexpr std::size_t kMaxYamlNodes = 100'000;

/// How the configuration is going to run. The rules that depend on it are the loader's too, so
/// that `teleopd --check-config [--sim-time]` refuses exactly what start-up refuses.
struct LoadOptions {
  bool sim_time{false};  ///< teleopd --sim-time: the loop runs on a simulated clock
};

/// Loads `path` (a regular file of at most kMaxConfigFileBytes), parses every section, loads the
/// robot model (and a replay master's recording) and validates cross-field rules and the rules
/// of every component start-up builds. Throws ConfigError listing every issue.
DaemonConfig load_config(const std::string& path, const LoadOptions& options = {});

/// Same from text (also the fuzzing entry point); `name` is used in messages, `base_dir` resolves
/// relative paths (robot files). The YAML rules (one document, no duplicate key, no tab in the
/// indentation, quotes closed on their line, at most kMaxYamlDepth levels) apply.
DaemonConfig parse_config(const std::string& text, const std::string& name,
                          const std::string& base_dir, const LoadOptions& options = {});

/// Loads a robot model file (the format of config/robots/*.yaml; a regular file of at most
/// kMaxRobotFileBytes). Throws ConfigError.
control::ChainDescription load_robot_model(const std::string& path);

/// Same from text; `name` is used in messages.
control::ChainDescription parse_robot_model(const std::string& text, const std::string& name);

/// The configuration file used when --config is not given: the installed one when it exists,
/// else config/teleopd.yaml of the source tree.
std::string default_config_path();

}  // namespace teleop::daemon
