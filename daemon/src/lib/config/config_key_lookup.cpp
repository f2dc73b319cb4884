// Looking keys up in the key table (config_keys.hpp): list indices and the two filter sections
// written as patterns, and the texts of a key's range and allowed values.
#include <cmath>
#include <string>
#include <string_view>

#include "teleop/core/number_text.hpp"
#include "teleop/daemon/config/config_keys.hpp"

namespace teleop::daemon {

std::string config_key_pattern(std::string_view path) {
  std::string out;
  out.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] == '[') {
      std::size_t j = i + 1;
      while (j < path.size() && path[j] >= '0' && path[j] <= '9') {
        ++j;
      }
      if (j > i + 1 && j < path.size() && path[j] == ']') {
        out += 'i';
        i = j - 1;
      }
    }
  }
  for (const std::string_view side : {"filters.master", "filters.slave"}) {
    if (out.compare(0, side.size(), side) == 0 &&
        (out.size() == side.size() || out[side.size()] == '.')) {
      out.replace(0, side.size(), "filters.*");
    }
  }
  return out;
}

const ConfigKey* find_config_key(std::string_view path) noexcept {
  std::string pattern;
  try {
    pattern = config_key_pattern(path);
  } catch (...) {
    return nullptr;
  }
  for (const ConfigKey& key : config_keys()) {
    if (key.path == pattern) {
      return &key;
    }
  }
  return nullptr;
}

bool KeyRange::contains(double v) const noexcept {
  if (std::isnan(v)) {
    return false;
  }
  if (min_exclusive ? !(v > min) : v < min) {
    return false;
  }
  return v <= max;
}

std::string KeyRange::describe(std::string_view upper_join) const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return min_exclusive ? "> " + format_number(min) + std::string(upper_join) + format_number(max)
                         : format_number(min) + ".." + format_number(max);
  }
  if (has_min) {
    return (min_exclusive ? "> " : ">= ") + format_number(min);
  }
  if (has_max) {
    return "<= " + format_number(max);
  }
  return "any number";
}

std::string ConfigKey::allowed_text() const {
  if (names == nullptr) {
    return std::string(allowed);
  }
  return allowed.empty() ? names() : names() + "; " + std::string(allowed);
}

std::string describe_for_docs(const KeyRange& range) {
  return range.describe(", <= ");
}

}  // namespace teleop::daemon
