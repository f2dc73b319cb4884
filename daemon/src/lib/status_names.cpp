// Names of the daemon states, control commands and results.
#include "teleop/daemon/control_command.hpp"
#include "teleop/daemon/status_snapshot.hpp"

namespace teleop::daemon {

std::string_view to_string(DaemonState state) noexcept {
  switch (state) {
    case DaemonState::kInit:
      return "init";
    case DaemonState::kConfiguringDrives:
      return "configuring-drives";
    case DaemonState::kEnabling:
      return "enabling";
    case DaemonState::kReady:
      return "ready";
    case DaemonState::kFollowing:
      return "following";
    case DaemonState::kFault:
      return "fault";
    case DaemonState::kStopping:
      return "stopping";
    case DaemonState::kStopped:
      return "stopped";
  }
  return "unknown";
}

std::string_view to_string(CommandType type) noexcept {
  switch (type) {
    case CommandType::kEngage:
      return "engage";
    case CommandType::kDisengage:
      return "disengage";
    case CommandType::kFaultReset:
      return "fault-reset";
    case CommandType::kSetScale:
      return "set-scale";
  }
  return "unknown";
}

std::string_view to_string(CommandResult result) noexcept {
  switch (result) {
    case CommandResult::kOk:
      return "ok";
    case CommandResult::kRejected:
      return "rejected";
    case CommandResult::kInvalidValue:
      return "invalid-value";
  }
  return "unknown";
}

}  // namespace teleop::daemon
