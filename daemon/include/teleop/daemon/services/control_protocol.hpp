#pragma once
// The control socket's wire protocol (docs/control-interface.md): one JSON object per line.
//   request:  {"cmd": "status" | "engage" | "disengage" | "fault-reset" | "set-scale" |
//                      "force-reset" | "record-start" | "record-stop" | "fixture-axis" |
//                      "fixture-region" | "fixture-clear" | "fixture-list",
//              "k": 2.0, "file": "run.csv", "mode": "constrain", "entry_m": [x, y, z], ...,
//              "id": any}
//   reply:    {"ok": true, "cmd": ..., ...}  or  {"ok": false, "error": "<what to do>", ...}
// Every request line is hostile input: parse_control_request() bounds its length and nesting,
// refuses every number JSON or a double cannot hold, unknown and duplicate keys, and throws only
// ControlProtocolError.
#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "teleop/core/error.hpp"
#include "teleop/daemon/exchange/control_wire.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"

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
  kFixtureAxis,    ///< replace the insertion axis (a loop command, CommandType::kFixture)
  kFixtureRegion,  ///< add a forbidden region (a loop command)
  kFixtureClear,   ///< remove the axis, the regions or both (a loop command)
  kFixtureList,    ///< the fixtures in use, from the status snapshot (not a loop command)
};

/// A parsed request.
struct ControlRequest {
  RequestKind kind{RequestKind::kStatus};  ///< what to do
  double k{0.0};                           ///< set-scale: the new k (finite, kMinScale..kMaxScale)
  std::string file;  ///< record-start: a plain file name (valid_recording_name), no directory
  /// fixture-axis / -region / -clear: the change (its kind set, the numbers finite and within
  /// the ranges of the YAML keys under `fixtures:`, the fixture's own rules checked except those
  /// against the workspace, which the loop checks).
  FixtureChange fixture{};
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

/// The fixtures of a status snapshot as JSON (its "fixtures" member, the fixture-list reply):
/// the axis, the regions, where the tip is and whether a fixture acted.
[[nodiscard]] nlohmann::json fixtures_to_json(const FixtureStatus& fixtures);

/// The rendered force of a status snapshot as JSON (its "haptics" member).
[[nodiscard]] nlohmann::json haptics_to_json(const HapticStatus& haptics);

/// Why `change` (a fixture-axis or fixture-region) breaks a rule of the fixture set
/// (control::validate of fixtures.hpp) with the workspace box `workspace_min_m`..`workspace_max_m`
/// [m], e.g. "\"target_m\": '[0.5, 0, 2]' is outside the workspace box ..."; empty when it breaks
/// none (and for the clear kinds).
[[nodiscard]] std::string fixture_change_problem(const FixtureChange& change,
                                                 const std::array<double, 3>& workspace_min_m,
                                                 const std::array<double, 3>& workspace_max_m);

/// The request name a loop command answers to ("engage", "set-scale", "fixture-axis", ...).
[[nodiscard]] std::string_view reply_name(const ControlCommand& command) noexcept;

/// `text` for a message: bytes outside printable ASCII (and the backslash) as \xNN, cut after
/// `max_bytes` bytes ("..." marks the cut).
[[nodiscard]] std::string printable_text(std::string_view text, std::size_t max_bytes);

/// One error reply line (ending in '\n').
[[nodiscard]] std::string error_reply(std::string_view message, const nlohmann::json& id = {});

}  // namespace teleop::daemon
