#include "teleop/hal/canopen/drive_fault.hpp"

namespace teleop::hal::canopen {

const char* fault_kind_name(FaultKind kind) noexcept {
  return teleop::to_name(kFaultKindNames, kind, "unknown fault")
      .data();  // a literal: NUL-terminated
}

}  // namespace teleop::hal::canopen
