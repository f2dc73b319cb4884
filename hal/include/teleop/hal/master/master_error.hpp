#pragma once
// Typed exception of the master HAL: open/start failures, bad configuration, malformed replay
// files.
#include <string>

#include "teleop/core/error.hpp"

namespace teleop::hal {

/// Error raised by master backends (never from latest()/set_force()). The message is meant for a
/// field engineer: it names the backend, the device or file, what went wrong and what to check.
class MasterError : public Error {
 public:
  /// Error with an actionable message.
  explicit MasterError(const std::string& message) : Error(message) {}
};

}  // namespace teleop::hal
