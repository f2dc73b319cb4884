#pragma once
// Where log lines go, and the spellings of `logging.target` and `logging.level` (teleopd.yaml and
// --log-level read the same tables).
#include <cstdint>

#include "teleop/core/enum_names.hpp"

namespace teleop::daemon {

/// Severity of an event (maps onto spdlog / syslog levels).
enum class Severity : std::uint8_t {
  kDebug = 0,
  kInfo = 1,
  kWarning = 2,
  kError = 3,
  kCritical = 4,
};

/// Where log lines go.
enum class LogSink : std::uint8_t {
  kAuto = 0,     ///< journald if stderr is the journal (JOURNAL_STREAM matches), else console
  kConsole = 1,  ///< stderr, with colours on a terminal
  kJournal = 2,  ///< sd_journal_send
};

/// Spellings of `logging.target`.
inline constexpr teleop::EnumNames<LogSink, 3> kLogSinkNames{{
    {LogSink::kAuto, "auto"},
    {LogSink::kJournal, "journal"},
    {LogSink::kConsole, "console"},
}};

/// Spellings of `logging.level` and --log-level: the minimum severity logged. trace logs what
/// debug does; off keeps only critical messages.
inline constexpr teleop::EnumNames<Severity, 6> kLogLevelNames{{
    {Severity::kDebug, "trace"},
    {Severity::kDebug, "debug"},
    {Severity::kInfo, "info"},
    {Severity::kWarning, "warn"},
    {Severity::kError, "error"},
    {Severity::kCritical, "off"},
}};

}  // namespace teleop::daemon
