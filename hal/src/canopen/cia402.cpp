#include "teleop/hal/canopen/cia402.hpp"

namespace teleop::hal::canopen {

Cia402State decode_statusword(std::uint16_t statusword) noexcept {
  const unsigned s = statusword;
  if ((s & 0x4FU) == 0x00U) {
    return Cia402State::kNotReadyToSwitchOn;
  }
  if ((s & 0x4FU) == 0x40U) {
    return Cia402State::kSwitchOnDisabled;
  }
  if ((s & 0x6FU) == 0x21U) {
    return Cia402State::kReadyToSwitchOn;
  }
  if ((s & 0x6FU) == 0x23U) {
    return Cia402State::kSwitchedOn;
  }
  if ((s & 0x6FU) == 0x27U) {
    return Cia402State::kOperationEnabled;
  }
  if ((s & 0x6FU) == 0x07U) {
    return Cia402State::kQuickStopActive;
  }
  if ((s & 0x4FU) == 0x0FU) {
    return Cia402State::kFaultReactionActive;
  }
  if ((s & 0x4FU) == 0x08U) {
    return Cia402State::kFault;
  }
  return Cia402State::kUnknown;
}

const char* cia402_state_name(Cia402State state) noexcept {
  // A value outside the enum reads as kUnknown; every name is a literal, so NUL-terminated.
  constexpr std::string_view kUnknownName =
      teleop::to_name(kCia402StateNames, Cia402State::kUnknown);
  return teleop::to_name(kCia402StateNames, state, kUnknownName).data();
}

std::uint16_t statusword::for_state(Cia402State state) noexcept {
  switch (state) {
    case Cia402State::kNotReadyToSwitchOn:
      return 0x0000;
    case Cia402State::kSwitchOnDisabled:
      return 0x0050;
    case Cia402State::kReadyToSwitchOn:
      return 0x0031;
    case Cia402State::kSwitchedOn:
      return 0x0033;
    case Cia402State::kOperationEnabled:
      return 0x0037;
    case Cia402State::kQuickStopActive:
      return 0x0017;
    case Cia402State::kFaultReactionActive:
      return 0x001F;
    case Cia402State::kFault:
      return 0x0018;
    case Cia402State::kUnknown:
      break;
  }
  return 0x0000;
}

Cia402Command decode_controlword(std::uint16_t controlword, std::uint16_t previous) noexcept {
  const unsigned c = controlword;
  if ((c & 0x80U) != 0 && (previous & 0x80U) == 0) {
    return Cia402Command::kFaultReset;
  }
  if ((c & 0x82U) == 0x00U) {
    return Cia402Command::kDisableVoltage;
  }
  if ((c & 0x86U) == 0x02U) {
    return Cia402Command::kQuickStop;
  }
  if ((c & 0x87U) == 0x06U) {
    return Cia402Command::kShutdown;
  }
  if ((c & 0x8FU) == 0x07U) {
    return Cia402Command::kSwitchOn;
  }
  if ((c & 0x8FU) == 0x0FU) {
    return Cia402Command::kEnableOperation;
  }
  return Cia402Command::kNone;
}

Cia402State next_state(Cia402State state, Cia402Command command) noexcept {
  using S = Cia402State;
  using C = Cia402Command;
  switch (state) {
    case S::kSwitchOnDisabled:
      return command == C::kShutdown ? S::kReadyToSwitchOn : state;  // transition 2
    case S::kReadyToSwitchOn:
      switch (command) {
        case C::kSwitchOn:
          return S::kSwitchedOn;  // 3
        case C::kEnableOperation:
          return S::kOperationEnabled;  // 3 + 4 ("switch on + enable operation")
        case C::kDisableVoltage:
        case C::kQuickStop:
          return S::kSwitchOnDisabled;  // 7
        default:
          return state;
      }
    case S::kSwitchedOn:
      switch (command) {
        case C::kEnableOperation:
          return S::kOperationEnabled;  // 4
        case C::kShutdown:
          return S::kReadyToSwitchOn;  // 6
        case C::kDisableVoltage:
        case C::kQuickStop:
          return S::kSwitchOnDisabled;  // 10
        default:
          return state;
      }
    case S::kOperationEnabled:
      switch (command) {
        case C::kSwitchOn:
          return S::kSwitchedOn;  // 5 (disable operation)
        case C::kShutdown:
          return S::kReadyToSwitchOn;  // 8
        case C::kDisableVoltage:
          return S::kSwitchOnDisabled;  // 9
        case C::kQuickStop:
          return S::kQuickStopActive;  // 11
        default:
          return state;
      }
    case S::kQuickStopActive:
      switch (command) {
        case C::kDisableVoltage:
          return S::kSwitchOnDisabled;  // 12
        case C::kEnableOperation:
          return S::kOperationEnabled;  // 16 (quick stop option codes 5..8)
        default:
          return state;
      }
    case S::kFault:
      return command == C::kFaultReset ? S::kSwitchOnDisabled : state;  // 15
    case S::kNotReadyToSwitchOn:
    case S::kFaultReactionActive:
    case S::kUnknown:
      break;
  }
  return state;
}

std::uint16_t next_enable_controlword(Cia402State state) noexcept {
  switch (state) {
    case Cia402State::kFault:
      return controlword::kFaultReset;
    case Cia402State::kSwitchOnDisabled:
    case Cia402State::kNotReadyToSwitchOn:
      return controlword::kShutdown;
    case Cia402State::kReadyToSwitchOn:
      return controlword::kSwitchOn;
    case Cia402State::kSwitchedOn:
    case Cia402State::kOperationEnabled:
      return controlword::kEnableOperation;
    case Cia402State::kQuickStopActive:
    case Cia402State::kFaultReactionActive:
    case Cia402State::kUnknown:
      break;
  }
  return controlword::kDisableVoltage;
}

}  // namespace teleop::hal::canopen
