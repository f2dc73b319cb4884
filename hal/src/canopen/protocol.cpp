#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

const char* nmt_state_name(NmtState state) noexcept {
  return teleop::to_name(kNmtStateNames, state).data();  // a literal: NUL-terminated
}

}  // namespace teleop::hal::canopen
