#pragma once
// CiA 402 power state machine: statusword decoding and controlword commands (CiA 402 part 2;
// docs/reference.md#cia-402-state-machine and #cia-402-controlword-and-statusword).
#include <cstdint>

#include "teleop/core/enum_names.hpp"

namespace teleop::hal::canopen {

/// States of the CiA 402 power state machine.
enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< statusword matches no row of the table
};

/// Decodes the state from a statusword (mask/value table of
/// docs/reference.md#cia-402-controlword-and-statusword).
Cia402State decode_statusword(std::uint16_t statusword) noexcept;

/// Names of the states (CiA 402 spelling, lower case; fault and status texts).
inline constexpr teleop::EnumNames<Cia402State, 9> kCia402StateNames{{
    {Cia402State::kNotReadyToSwitchOn, "not ready to switch on"},
    {Cia402State::kSwitchOnDisabled, "switch on disabled"},
    {Cia402State::kReadyToSwitchOn, "ready to switch on"},
    {Cia402State::kSwitchedOn, "switched on"},
    {Cia402State::kOperationEnabled, "operation enabled"},
    {Cia402State::kQuickStopActive, "quick stop active"},
    {Cia402State::kFaultReactionActive, "fault reaction active"},
    {Cia402State::kFault, "fault"},
    {Cia402State::kUnknown, "unknown (statusword matches no CiA 402 state)"},
}};

/// Name of a state ("operation enabled", ...; kCia402StateNames). Static string.
const char* cia402_state_name(Cia402State state) noexcept;

/// Statusword bits.
namespace statusword {
inline constexpr std::uint16_t kReadyToSwitchOn = 1U << 0;
inline constexpr std::uint16_t kSwitchedOn = 1U << 1;
inline constexpr std::uint16_t kOperationEnabled = 1U << 2;
inline constexpr std::uint16_t kFault = 1U << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1U << 4;
inline constexpr std::uint16_t kQuickStop = 1U << 5;  ///< active low: 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1U << 6;
inline constexpr std::uint16_t kWarning = 1U << 7;
inline constexpr std::uint16_t kRemote = 1U << 9;
inline constexpr std::uint16_t kTargetReached = 1U << 10;
inline constexpr std::uint16_t kInternalLimit = 1U << 11;
inline constexpr std::uint16_t kCspTargetIgnored = 1U << 12;  ///< CSP: 1 = target followed
inline constexpr std::uint16_t kFollowingError = 1U << 13;    ///< CSP: following error
/// The statusword a drive reports in `state` (bits 0-6 only, voltage enabled where applicable).
std::uint16_t for_state(Cia402State state) noexcept;
}  // namespace statusword

/// Controlword values (bits 0-3 and 7; CiA 402 controlword 0x6040,
/// docs/reference.md#cia-402-controlword-and-statusword).
namespace controlword {
inline constexpr std::uint16_t kShutdown = 0x0006;          ///< → ready to switch on
inline constexpr std::uint16_t kSwitchOn = 0x0007;          ///< → switched on
inline constexpr std::uint16_t kEnableOperation = 0x000F;   ///< → operation enabled
inline constexpr std::uint16_t kDisableVoltage = 0x0000;    ///< → switch on disabled
inline constexpr std::uint16_t kQuickStop = 0x0002;         ///< → quick stop active
inline constexpr std::uint16_t kDisableOperation = 0x0007;  ///< → switched on
inline constexpr std::uint16_t kFaultReset = 0x0080;        ///< rising edge of bit 7
inline constexpr std::uint16_t kHalt = 0x0100;              ///< bit 8
}  // namespace controlword

/// The command a controlword asks for (decoded by the drive side).
enum class Cia402Command : std::uint8_t {
  kNone,  ///< no recognised command (keep state)
  kShutdown,
  kSwitchOn,  ///< also "disable operation" (same bits): context decides
  kEnableOperation,
  kDisableVoltage,
  kQuickStop,
  kFaultReset,  ///< rising edge of bit 7 (needs the previous controlword)
};

/// Decodes the command of `controlword` given the previous one (for the fault-reset edge).
Cia402Command decode_controlword(std::uint16_t controlword, std::uint16_t previous) noexcept;

/// The transition a drive makes on `command` from `state` (CiA 402 state machine, drive side).
/// Transitions that need an internal event (fault reaction done, quick stop done) are not included.
Cia402State next_state(Cia402State state, Cia402Command command) noexcept;

/// The controlword that moves a drive one step from `state` towards operation enabled (master
/// side, one transition per confirmed statusword). In kFault it returns kFaultReset (the caller
/// must first send a controlword without bit 7 to produce the edge); in kOperationEnabled it keeps
/// kEnableOperation.
std::uint16_t next_enable_controlword(Cia402State state) noexcept;

}  // namespace teleop::hal::canopen
