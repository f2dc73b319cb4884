#include "teleop/daemon/config/config_error.hpp"

namespace teleop::daemon {
namespace {
std::string join(const std::vector<ConfigIssue>& issues) {
  std::string out;
  for (const ConfigIssue& i : issues) {
    out += out.empty() ? "" : "\n";
    out += i.to_string();
  }
  return out;
}
}  // namespace

std::string ConfigIssue::to_string() const {
  std::string out;
  if (!file.empty()) {
    out += file + ":";
  }
  if (line > 0) {
    out += std::to_string(line) + ":" + std::to_string(column) + ":";
  }
  if (!out.empty()) {
    out += " ";
  }
  if (!path.empty()) {
    out += path + ": ";
  }
  out += message;
  return out;
}

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : Error(join(issues)), issues_(std::move(issues)) {}

}  // namespace teleop::daemon
