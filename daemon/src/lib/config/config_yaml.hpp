#pragma once
// Loading one YAML document under teleopd's input rules (docs/configuration.md, "Input limits"):
// no tab in the indentation, every quoted string closed on the line it opens, at most
// kMaxYamlDepth levels of nesting and kMaxYamlNodes values, one document per file, no key twice
// in a map. Each break of a rule is a ConfigIssue with the line, the column and the fix.
#include <yaml-cpp/yaml.h>

#include <string>

namespace teleop::daemon::detail {

/// Parses `text` (`name` is used in messages) into its single document (a null node for an
/// empty text). Throws ConfigError listing every rule broken.
YAML::Node load_yaml_document(const std::string& text, const std::string& name);

}  // namespace teleop::daemon::detail
