#pragma once
// teleopctl status for people: the status reply's state, scale, loop, tracking, latency, IK,
// guard, fixtures, buses, drives, recording and journal lines (docs/control-interface.md).
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

namespace teleop::tools {

/// The motion scale of a status member `scale_k`: "[1, 2, 3]" (x, y, z) from a daemon that sends
/// the vector, "2" from one that sends a number, "?" for anything else.
[[nodiscard]] std::string scale_text(const nlohmann::json& scale_k);

/// Prints a status reply (its `status` member and, when present, `recording` and `log`).
void print_status(const nlohmann::json& reply, std::ostream& out);

}  // namespace teleop::tools
