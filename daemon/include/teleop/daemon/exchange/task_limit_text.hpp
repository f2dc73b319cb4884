#pragma once
// The texts of a limited task (TaskLimitStatus) for the status interface, the journal and the
// run summary.
#include <string>
#include <string_view>

#include "teleop/daemon/exchange/status_snapshot.hpp"

namespace teleop::daemon {

/// "upper position limit", "lower velocity limit" (no allocation).
[[nodiscard]] std::string_view limit_kind_text(bool upper, bool position) noexcept;
/// "joint 5 at its upper position limit", or "" when `s` has no joint (allocates).
[[nodiscard]] std::string limit_cause_text(const TaskLimitStatus& s);

}  // namespace teleop::daemon
