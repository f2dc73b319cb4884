#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

const char* nmt_state_name(NmtState state) noexcept {
  switch (state) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
    case NmtState::kUnknown:
      break;
  }
  return "unknown";
}

}  // namespace teleop::hal::canopen
