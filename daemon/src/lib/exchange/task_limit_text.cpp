#include "teleop/daemon/exchange/task_limit_text.hpp"

namespace teleop::daemon {

std::string_view limit_kind_text(bool upper, bool position) noexcept {
  if (position) {
    return upper ? "upper position limit" : "lower position limit";
  }
  return upper ? "velocity limit (moving up)" : "velocity limit (moving down)";
}

std::string limit_cause_text(const TaskLimitStatus& s) {
  if (s.joint < 0) {
    return {};
  }
  return "joint " + std::to_string(s.joint + 1) + " at its " +
         std::string(limit_kind_text(s.upper, s.position));
}

}  // namespace teleop::daemon
