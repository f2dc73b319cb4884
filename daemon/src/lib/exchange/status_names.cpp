// Names of the daemon states, control commands and results (status output, control socket).
#include "teleop/core/enum_names.hpp"
#include "teleop/daemon/exchange/control_command.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"

namespace teleop::daemon {
namespace {

constexpr teleop::EnumNames<DaemonState, 8> kDaemonStateNames{{
    {DaemonState::kInit, "init"},
    {DaemonState::kConfiguringDrives, "configuring-drives"},
    {DaemonState::kEnabling, "enabling"},
    {DaemonState::kReady, "ready"},
    {DaemonState::kFollowing, "following"},
    {DaemonState::kFault, "fault"},
    {DaemonState::kStopping, "stopping"},
    {DaemonState::kStopped, "stopped"},
}};

constexpr teleop::EnumNames<CommandType, 6> kCommandTypeNames{{
    {CommandType::kEngage, command_name::kEngage},
    {CommandType::kDisengage, command_name::kDisengage},
    {CommandType::kFaultReset, command_name::kFaultReset},
    {CommandType::kSetScale, command_name::kSetScale},
    {CommandType::kForceReset, command_name::kForceReset},
    {CommandType::kFixture, "fixture"},  // fixture-axis, fixture-region, fixture-clear
}};

constexpr teleop::EnumNames<CommandResult, 3> kCommandResultNames{{
    {CommandResult::kOk, "ok"},
    {CommandResult::kRejected, "rejected"},
    {CommandResult::kInvalidValue, "invalid-value"},
}};

}  // namespace

std::string_view to_string(DaemonState state) noexcept {
  return teleop::to_name(kDaemonStateNames, state);
}

std::string_view to_string(CommandType type) noexcept {
  return teleop::to_name(kCommandTypeNames, type);
}

std::string_view to_string(CommandResult result) noexcept {
  return teleop::to_name(kCommandResultNames, result);
}

}  // namespace teleop::daemon
