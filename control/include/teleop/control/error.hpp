#pragma once
// The one base of every exception teleopd throws. It lives in control/ because control/ is the
// innermost module (Eigen only); the header needs nothing but the standard library, so hal/ and
// the tools use it through the header-only target teleop_error without linking control/.
#include <stdexcept>
#include <string>

namespace teleop {

/// Base of every teleopd exception. Each module derives its own types from it (e.g.
/// control::ParameterError, hal::MasterError, hal::canopen::CanopenError, daemon::ConfigError);
/// `what()` is a message a field engineer can act on. Catching std::exception still works.
class Error : public std::runtime_error {
 public:
  /// Error with an actionable message.
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace teleop
