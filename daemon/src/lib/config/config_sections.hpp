#pragma once
// Section parsers of the configuration loader (private).
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config_reader.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/config/config_loader.hpp"
#include "teleop/daemon/config/controller_setup.hpp"

namespace teleop::daemon::detail {

/// Parses `loop:`.
void parse_loop(MapReader& r, LoopConfig& out);
/// Parses `master:`.
void parse_master(MapReader& r, MasterSection& out);
/// Parses `filters.master:` or `filters.slave:`.
void parse_filter(MapReader& r, control::FilterConfig& out);
/// Parses `mapping:`.
void parse_mapping(MapReader& r, MappingConfig& out);
/// Parses the joints of a robot model (file or inline); `source` is recorded.
void parse_robot(MapReader& r, control::ChainDescription& out);
/// Parses `slave:` (robot file resolved against `base_dir`).
void parse_slave(MapReader& r, SlaveConfig& out, const std::string& base_dir);
/// Parses `can:`.
void parse_can(MapReader& r, CanConfig& out);
/// Parses `safety:`, `logging:`, `recording:`, `control_socket:`.
void parse_safety(MapReader& r, SafetyConfig& out);
/// Parses `logging:`.
void parse_logging(MapReader& r, LoggingConfig& out);
/// Parses `recording:`.
void parse_recording(MapReader& r, RecordingConfig& out);
/// Parses `control_socket:`.
void parse_control_socket(MapReader& r, ControlSocketConfig& out);
/// Parses `fixtures:` (the insertion axis, at most control::kMaxFixtureRegions regions).
void parse_fixtures(MapReader& r, control::FixtureConfig& out);
/// Parses `haptics:`.
void parse_haptics(MapReader& r, control::HapticConfig& out);
/// Cross-field rules over a parsed configuration; issues go to `ctx` at the nodes of `root`.
void validate(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg,
              const LoadOptions& options);
/// The rules of every component TeleopApp builds (controller, filters, IK, master device, master
/// speed monitor, drive system), each issue at the YAML key its field comes from.
void validate_components(ConfigContext& ctx, const YAML::Node& root, const DaemonConfig& cfg,
                         const LoadOptions& options);
/// The rules of the fixture set (against `slave.workspace`) and of the haptic renderer (against
/// haptic_device_limits() of controller_setup.hpp), each issue at its key under `fixtures` /
/// `haptics`.
void validate_fixture_components(ConfigContext& ctx, const YAML::Node& root,
                                 const DaemonConfig& cfg);
/// Records `message` at the YAML key `key` ("a.b[2].c"): at the line of the deepest part of it
/// the file has (a key left at its default is reported at its section). With `skip_duplicate`
/// nothing is recorded when the same issue is already there (a rule two components share).
void report_at_key(ConfigContext& ctx, const YAML::Node& root, const std::string& key,
                   const std::string& message, bool skip_duplicate = false);

/// The drive system's one field the loader fills by a unit conversion: its cycle period from the
/// loop rate (parse_config).
inline constexpr UnitConversion kDrivePeriodConversion[] = {{"cycle_period_s", "loop.rate_hz"}};

/// Records the issues of a component whose configuration is read from the keys under `section`
/// ("can"; "" for one laid out as the whole file): each at `section.field` (the fields are named
/// as the keys), or, for a field in `converted`, at the key it is converted from.
void report_component(ConfigContext& ctx, const YAML::Node& root, std::string_view section,
                      const std::vector<teleop::FieldIssue>& issues,
                      std::span<const UnitConversion> converted = {}, bool skip_duplicate = false);

/// A parameter of a component's validate() and the key the daemon passes for it.
struct ArgumentKey {
  std::string_view argument;  ///< the parameter, as validate() names it in its issues
  std::string_view key;       ///< the key its value comes from
};
/// Records the issues of a validate() that takes arguments, not a configuration: each at the key
/// of the argument it names (the section of the first key when it names none of them).
void report_arguments(ConfigContext& ctx, const YAML::Node& root,
                      const std::vector<teleop::FieldIssue>& issues,
                      std::initializer_list<ArgumentKey> arguments);

}  // namespace teleop::daemon::detail
