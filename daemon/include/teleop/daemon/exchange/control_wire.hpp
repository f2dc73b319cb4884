#pragma once
// The control socket's wire vocabulary, written once: the request names and the set-scale range.
// The daemon's protocol (control_protocol.hpp), its commands (control_command.hpp) and the client
// (teleopctl) take them from here. Header-only, on teleop_core's headers only: teleopctl does not
// link the daemon library.
#include <string>
#include <string_view>

#include "teleop/daemon/config/scale_range.hpp"

namespace teleop::daemon {

/// Wire names of the requests ("cmd" of a request line, docs/control-interface.md).
namespace command_name {
inline constexpr std::string_view kStatus = "status";             ///< RequestKind::kStatus
inline constexpr std::string_view kEngage = "engage";             ///< CommandType::kEngage
inline constexpr std::string_view kDisengage = "disengage";       ///< CommandType::kDisengage
inline constexpr std::string_view kFaultReset = "fault-reset";    ///< CommandType::kFaultReset
inline constexpr std::string_view kSetScale = "set-scale";        ///< CommandType::kSetScale
inline constexpr std::string_view kForceReset = "force-reset";    ///< CommandType::kForceReset
inline constexpr std::string_view kRecordStart = "record-start";  ///< RequestKind::kRecordStart
inline constexpr std::string_view kRecordStop = "record-stop";    ///< RequestKind::kRecordStop
inline constexpr std::string_view kFixtureAxis = "fixture-axis";  ///< RequestKind::kFixtureAxis
inline constexpr std::string_view kFixtureRegion =
    "fixture-region";                                               ///< RequestKind::kFixtureRegion
inline constexpr std::string_view kFixtureClear = "fixture-clear";  ///< RequestKind::kFixtureClear
inline constexpr std::string_view kFixtureList = "fixture-list";    ///< RequestKind::kFixtureList
}  // namespace command_name

}  // namespace teleop::daemon
