#pragma once
// The one base of every exception teleopd throws, part of the vocabulary library teleop_core
// (control/core/, below every module), so hal/, the tools and teleopctl use it without control/.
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
