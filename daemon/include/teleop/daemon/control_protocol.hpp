#pragma once
// The control socket's wire protocol (docs/control-interface.md): one JSON object per line.
//   request:  {"cmd": "status" | "engage" | "disengage" | "fault-reset" | "set-scale" |
//                      "record-start" | "record-stop", "k": 2.0, "file": "run.csv", "id": any}
//   reply:    {"ok": true, "cmd": ..., ...}  or  {"ok": false, "error": "<what to do>", ...}
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

#include "teleop/daemon/status_snapshot.hpp"

namespace teleop::daemon {

/// A request line that cannot be served (malformed JSON, unknown command, bad argument).
class ControlProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a request asks for.
enum class RequestKind : std::uint8_t {
  kStatus,
  kEngage,
  kDisengage,
  kFaultReset,
  kSetScale,
  kRecordStart,
  kRecordStop,
};

/// A parsed request.
struct ControlRequest {
  RequestKind kind{RequestKind::kStatus};  ///< what to do
  double k{0.0};                           ///< set-scale: the new k (finite, > 0)
  std::string file;                        ///< record-start: file name
  nlohmann::json id;                       ///< echoed back in the reply (null when absent)
};

/// Smallest and largest motion scale accepted by set-scale.
inline constexpr double kMinScale = 0.01;
/// Largest motion scale accepted by set-scale.
inline constexpr double kMaxScale = 100.0;

/// Parses one request line; throws ControlProtocolError with a message for the operator.
[[nodiscard]] ControlRequest parse_control_request(std::string_view line);

/// The wire name of a request kind ("status", "set-scale", ...).
[[nodiscard]] std::string_view to_string(RequestKind kind) noexcept;

/// The status snapshot as JSON (the "status" member of a status reply).
[[nodiscard]] nlohmann::json status_to_json(const StatusSnapshot& status);

/// One error reply line (ending in '\n').
[[nodiscard]] std::string error_reply(std::string_view message, const nlohmann::json& id = {});

}  // namespace teleop::daemon
