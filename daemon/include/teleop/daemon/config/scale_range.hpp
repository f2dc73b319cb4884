#pragma once
// The range of the motion scale k: `mapping.k` in teleopd.yaml and the control socket's set-scale
// accept the same values. Header-only (teleopctl uses it without linking the daemon library).
#include <string>
#include <string_view>

#include "teleop/core/number_text.hpp"

namespace teleop::daemon {

/// Smallest motion scale k accepted by set-scale.
inline constexpr double kMinScale = 0.01;
/// Largest motion scale k accepted by set-scale.
inline constexpr double kMaxScale = 100.0;

/// The set-scale range as messages write it: kMinScale, `separator`, kMaxScale ("0.01 .. 100").
[[nodiscard]] inline std::string scale_range_text(std::string_view separator) {
  return format_number(kMinScale) + std::string(separator) + format_number(kMaxScale);
}

}  // namespace teleop::daemon
