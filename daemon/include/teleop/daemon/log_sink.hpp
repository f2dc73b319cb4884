#pragma once
// Where log lines go, and the spellings of `logging.target` and `logging.level` (teleopd.yaml and
// --log-level read the same tables).
#include <cstdint>

#include "teleop/control/enum_names.hpp"
#include "teleop/daemon/event_record.hpp"

namespace teleop::daemon {

/// Where log lines go.
enum class LogSink : std::uint8_t {
  kAuto = 0,     ///< journald if stderr is the journal (JOURNAL_STREAM matches), else console
  kConsole = 1,  ///< stderr, with colours on a terminal
  kJournal = 2,  ///< sd_journal_send
};

/// Spellings of `logging.target`.
inline constexpr control::EnumNames<LogSink, 3> kLogSinkNames{{
    {LogSink::kAuto, "auto"},
    {LogSink::kJournal, "journal"},
    {LogSink::kConsole, "console"},
}};

/// Spellings of `logging.level` and --log-level: the minimum severity logged. trace logs what
/// debug does; off keeps only critical messages.
inline constexpr control::EnumNames<Severity, 6> kLogLevelNames{{
    {Severity::kDebug, "trace"},
    {Severity::kDebug, "debug"},
    {Severity::kInfo, "info"},
    {Severity::kWarning, "warn"},
    {Severity::kError, "error"},
    {Severity::kCritical, "off"},
}};

}  // namespace teleop::daemon
