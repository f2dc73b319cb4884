#pragma once
// Numbers in messages, one spelling everywhere (configuration errors and key table, replay file
// errors, teleopctl): a whole number as an integer ("1000000", not "1e+06"), any other as the
// shortest general form with `significant` digits. Header-only: teleopctl, which links only
// teleop_core, uses it too. Not for the real-time path (allocates).
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace teleop {

/// `v` as message text: integral values below 1e15 as integers, others with `significant`
/// significant digits (std::defaultfloat); "nan", "inf", "-inf" as the stream writes them.
[[nodiscard]] inline std::string format_number(double v, int significant = 6) {
  std::ostringstream os;
  if (std::isfinite(v) && std::abs(v) < 1e15 && v == std::floor(v)) {
    os << static_cast<long long>(v);
  } else {
    os << std::setprecision(significant) << v;
  }
  return os.str();
}

/// `v` with exactly `decimals` digits after the point (std::fixed), e.g. for tables.
[[nodiscard]] inline std::string format_fixed(double v, int decimals) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(decimals) << v;
  return os.str();
}

}  // namespace teleop
