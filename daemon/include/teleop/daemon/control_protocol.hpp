#pragma once
// The control socket's wire protocol (docs/control-interface.md): one JSON object per line.
//   request:  {"cmd": "status" | "engage" | "disengage" | "fault-reset" | "set-scale" |
//                      "record-start" | "record-stop", "k": 2.0, "file": "run.csv", "id": any}
//   reply:    {"ok": true, "cmd": ..., ...}  or  {"ok": false, "error": "<what to do>", ...}
// Every request line is hostile input: parse_control_request() bounds its length and nesting,
// refuses every number JSON or a double cannot hold, unknown and duplicate keys, and throws only
// ControlProtocolError.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "teleop/control/error.hpp"
#include "teleop/daemon/control_wire.hpp"
#include "teleop/daemon/status_snapshot.hpp"

namespace teleop::daemon {

/// A request line that cannot be served (malformed JSON, unknown command, bad argument).
class ControlProtocolError : public Error {
 public:
  using Error::Error;
};

/// What a request asks for.
enum class RequestKind : std::uint8_t {
  kStatus,
  kEngage,
  kDisengage,
  kFaultReset,
  kSetScale,
  kForceReset,
  kRecordStart,
  kRecordStop,
};

/// A parsed request.
struct ControlRequest {
  RequestKind kind{RequestKind::kStatus};  ///< what to do
  double k{0.0};                           ///< set-scale: the new k (finite, kMinScale..kMaxScale)
  std::string file;   ///< record-start: a plain file name (valid_recording_name), no directory
  nlohmann::json id;  ///< echoed back in the reply: null (absent), a string or a number
};

/// Longest request line parse_control_request() accepts [bytes] (the server's own limit,
/// ControlServerConfig::max_request_bytes, is usually smaller).
inline constexpr std::size_t kMaxRequestLineBytes = 65536;
/// Deepest nesting of arrays and objects in a request (a request is one flat object).
inline constexpr int kMaxRequestDepth = 4;
/// Longest string id [bytes].
inline constexpr std::size_t kMaxRequestIdBytes = 256;

/// Parses one request line (without its '\n'); throws ControlProtocolError, and only that, with
/// a message for the operator. Any byte sequence is a valid argument.
[[nodiscard]] ControlRequest parse_control_request(std::string_view line);

/// The wire name of a request kind ("status", "set-scale", ...).
[[nodiscard]] std::string_view to_string(RequestKind kind) noexcept;

/// The status snapshot as JSON (the "status" member of a status reply).
[[nodiscard]] nlohmann::json status_to_json(const StatusSnapshot& status);

/// `text` for a message: bytes outside printable ASCII (and the backslash) as \xNN, cut after
/// `max_bytes` bytes ("..." marks the cut).
[[nodiscard]] std::string printable_text(std::string_view text, std::size_t max_bytes);

/// One error reply line (ending in '\n').
[[nodiscard]] std::string error_reply(std::string_view message, const nlohmann::json& id = {});

}  // namespace teleop::daemon
