#pragma once
// Errors found in a teleopd configuration file: each names the key path, the place in the file
// (line:column, 1-based), the offending value and what is allowed, so a field engineer can fix the
// file without reading the source.
#include <string>
#include <vector>

#include "teleop/core/error.hpp"

namespace teleop::daemon {

/// One problem in a configuration file.
struct ConfigIssue {
  std::string file;     ///< file name as given (may be empty for in-memory text)
  int line{0};          ///< 1-based line, 0 when unknown
  int column{0};        ///< 1-based column, 0 when unknown
  std::string path;     ///< dotted key path, e.g. "can.drives[2].node_id"
  std::string message;  ///< what is wrong and what is allowed

  /// "file:line:column: path: message" (parts that are unknown are left out).
  [[nodiscard]] std::string to_string() const;
};

/// Thrown when a configuration cannot be used; carries every issue found (not only the first).
class ConfigError : public Error {
 public:
  /// Builds the exception from a non-empty list of issues.
  explicit ConfigError(std::vector<ConfigIssue> issues);
  /// Every issue, in file order.
  [[nodiscard]] const std::vector<ConfigIssue>& issues() const noexcept { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace teleop::daemon
