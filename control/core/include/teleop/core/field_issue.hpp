#pragma once
// A problem with one field of a component's configuration, found by the component's pure
// validate() (which its constructor also runs, so there is one rule set). `field` is the path
// relative to the component's configuration struct ("kp", "mock.radius_m", "drives[2].node_id");
// the configuration loader maps it to the YAML key, line and column.
#include <string>
#include <vector>

namespace teleop {

/// One problem with one field.
struct FieldIssue {
  std::string field;    ///< path relative to the component's config, e.g. "master_filter.order"
  std::string message;  ///< what is wrong and what is allowed, e.g. "'0' ...; allowed: > 0"
};

/// "field: message; field: message" (for exception texts).
std::string describe(const std::vector<FieldIssue>& issues);

/// Appends `issues` to `out` with `prefix` put before each field (e.g. "master_filter.").
void append_prefixed(std::vector<FieldIssue>& out, const std::string& prefix,
                     const std::vector<FieldIssue>& issues);

}  // namespace teleop
