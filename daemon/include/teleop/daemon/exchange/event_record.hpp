#pragma once
// Fixed-size log events that the real-time loop hands to the logger thread (EventQueue). The loop
// never calls spdlog: it fills an EventRecord and pushes it; the logger formats it later.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "teleop/daemon/config/log_sink.hpp"

namespace teleop::daemon {

/// What happened. Each code has a message template (event_code.cpp) that uses the numeric
/// arguments {0}..{3} and the text {4} of the record.
enum class EventCode : std::uint16_t {
  kGeneric = 0,          ///< "{4}" — free text only
  kStateChange = 1,      ///< "state {4}" — text: "ready -> following"; arg0 cycle
  kOverrun = 2,          ///< "overrun: cycle {0} took {1} us (period {2} us), {3} consecutive"
  kMasterStale = 3,      ///< "master sample stale for {0} ms (limit {1} ms)"
  kMasterInvalid = 4,    ///< "master sample not finite ({4})"
  kMasterJump = 5,       ///< "master jumped {0} mm in one cycle (limit {1} mm)"
  kDriveFault = 6,       ///< "drive {0}: fault, statusword 0x{1:04x} {4}"
  kDriveEmcy = 7,        ///< "drive {0}: EMCY 0x{1:04x} register 0x{2:02x}"
  kHeartbeatLost = 8,    ///< "drive {0}: {4} ({1} ms since its last heartbeat, limit {2} ms)"
  kBusOff = 9,           ///< "bus {4}: bus-off"
  kCanTxError = 10,      ///< "bus {4}: send failed (errno {0}), {1} frames dropped"
  kLimitClamped = 11,    ///< "joint {0}: command {1} clamped to {2} ({4})"
  kCommand = 12,         ///< "command {4} (id {0}): result {1}"
  kFaultReset = 13,      ///< "fault reset ({4})"
  kEngaged = 14,         ///< "engaged: k = [{0}, {1}, {2}], anchors re-captured" (x, y, z)
  kDisengaged = 15,      ///< "disengaged ({4})"
  kDrivesEnabled = 16,   ///< "{0} drives enabled"
  kDrivesDisabled = 17,  ///< "{0} drives disabled, {1} in fault, {2} not responding, {3} not ..."
  kWorkspaceClamp = 18,  ///< "slave target clamped to workspace on axis {0} ({1} m)"
  kMasterSpeed = 19,     ///< "master moved at {0} m/s over {1} ms (limit {2} m/s)"
  kTrackingError = 20,   ///< "{4} tracking error {0} mm (limit {1} mm)"
  kTipSpeedClamp = 21,   ///< "slave tip speed clamped to {0} m/s"
  kLatencyIdentified = 22,   ///< "servo latency identified: {0} ms (compensating {1} ms, ...)"
  kTipLimited = 23,          ///< "tip limited: joint {0} at its {4}"
  kOrientationLimited = 24,  ///< "orientation limited: joint {0} at its {4}"
  kMasterCalibration = 25,   ///< "master {4}" (not calibrated: what to do / calibrated)
  kMasterForceFault = 26,    ///< "master force fault, force output off: {4}"
  kFixtureChanged = 27,      ///< "fixtures: {4} ({0} regions)"
  kFixtureContact = 28,      ///< "fixture {4}: {0} mm to the stop, {1} mm off the axis"
  kPassivity = 29,           ///< "passivity controller acting: energy {0} mJ, damping {1} N s/m"
  kLoopStall = 30,           ///< "loop stalled {0} ms ({1} cycles missed): {4}" (limit {2} ms)
  /// "master orientation jumped {0} rad in one sample, {1} ms after the previous (limit {2} rad)"
  kMasterOrientationJump = 31,
  /// "master turned at {0} rad/s over {1} ms (limit {2} rad/s)"
  kMasterAngularSpeed = 32,
  kCount = 33,  ///< number of codes (not an event)
};

/// Message template of a code ("{4}" for unknown codes).
[[nodiscard]] std::string_view event_template(EventCode code) noexcept;
/// Short name of a code ("overrun", "drive-fault", ...), used as the journal field TELEOP_EVENT.
[[nodiscard]] std::string_view event_name(EventCode code) noexcept;

/// Bytes of free text in a record (including the terminating NUL).
inline constexpr std::size_t kEventTextBytes = 48;

/// One event: 96 bytes, trivially copyable.
struct EventRecord {
  std::int64_t t_ns{0};                      ///< loop clock time [ns]
  EventCode code{EventCode::kGeneric};       ///< what happened
  Severity severity{Severity::kInfo};        ///< how bad
  std::array<double, 4> args{};              ///< numeric arguments {0}..{3}
  std::array<char, kEventTextBytes> text{};  ///< short text {4}, NUL-terminated
};

/// The text {4} of an event (up to its NUL).
[[nodiscard]] inline std::string_view event_text(const EventRecord& event) noexcept {
  std::size_t n = 0;
  while (n < kEventTextBytes && event.text[n] != '\0') {
    ++n;
  }
  return {event.text.data(), n};
}

/// Builds an EventRecord (RT-safe: no allocation; `text` is truncated to fit).
[[nodiscard]] EventRecord make_event(EventCode code, Severity severity, std::int64_t t_ns,
                                     std::string_view text = {}, double a0 = 0.0, double a1 = 0.0,
                                     double a2 = 0.0, double a3 = 0.0) noexcept;

}  // namespace teleop::daemon
