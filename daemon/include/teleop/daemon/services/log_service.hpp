#pragma once
// Logging for teleopd: an spdlog async logger (journald under systemd, console otherwise) for the
// non-real-time threads, and a logger thread that drains the loop's EventQueue, rate-limits
// repeated events and formats them. The loop only ever touches events() (EventQueue::push/emit).
// Losses are counted live and said at the time: events the queue dropped and lines the async
// logger overwrote (its queue overruns its oldest line when the sink cannot keep up) each get a
// line naming how many, at most once per kLossReportPeriodNs.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <unordered_map>

#include "teleop/daemon/config/log_sink.hpp"
#include "teleop/daemon/exchange/event_queue.hpp"
#include "teleop/daemon/services/log_rate_limiter.hpp"

namespace spdlog {
class logger;
namespace sinks {
class sink;
}  // namespace sinks
namespace details {
class thread_pool;
}  // namespace details
}  // namespace spdlog

namespace teleop::daemon {

/// Logging settings (the `logging:` section of the YAML config).
struct LogConfig {
  LogSink sink{LogSink::kAuto};               ///< destination
  Severity level{Severity::kInfo};            ///< minimum severity logged
  RateLimitConfig rate_limit{};               ///< repeated-event limiting
  std::chrono::milliseconds drain_period{5};  ///< how often the logger thread wakes [ms]
  std::string ident{"teleopd"};               ///< SYSLOG_IDENTIFIER / logger name
  std::size_t queue_lines{8192};              ///< capacity of the async logger's queue [lines]
};

/// Shortest time between two loss lines [ns] (losses in between are summed into the next).
inline constexpr std::int64_t kLossReportPeriodNs = 1'000'000'000;

/// Counters of the logging path.
struct LogStats {
  std::uint64_t events_logged{0};      ///< events formatted and handed to spdlog
  std::uint64_t events_suppressed{0};  ///< events held back by the rate limiter
  std::uint64_t events_dropped{0};     ///< events lost because the EventQueue was full
  std::uint64_t summaries{0};          ///< "repeated N times" lines written
  /// Lines the async logger lost: its queue was full and overwrote its oldest line (spdlog
  /// thread_pool overrun counter).
  std::uint64_t lines_lost{0};
  std::uint64_t loss_reports{0};  ///< "log: N ... dropped/lost" lines written
};

/// True when stderr is connected to the journal (JOURNAL_STREAM names stderr's device:inode).
[[nodiscard]] bool stderr_is_journal() noexcept;

/// Parses "debug|info|warning|warn|error|critical" (case-sensitive); throws ConfigError naming
/// the allowed values otherwise.
[[nodiscard]] Severity parse_severity(const std::string& text);

/// Formats an event into its message text (without time stamp); never throws.
[[nodiscard]] std::string format_event(const EventRecord& event);

/// Owns the spdlog logger and the event-drain thread.
class LogService {
 public:
  /// Builds the logger. `sink_override` (tests) replaces the sink chosen from `config.sink`.
  explicit LogService(LogConfig config, std::shared_ptr<spdlog::sinks::sink> sink_override = {});
  /// Stops the drain thread (flushing every queued event and pending summary).
  ~LogService();
  LogService(const LogService&) = delete;
  LogService& operator=(const LogService&) = delete;

  /// Starts the drain thread.
  void start();
  /// Drains what is left, writes pending summaries, flushes the sink, joins the thread. Idempotent.
  void stop();

  /// The loop's side: push events here (single producer).
  [[nodiscard]] EventQueue& events() noexcept { return events_; }
  /// The spdlog logger for non-real-time threads (thread-safe, never blocks: overrun-oldest).
  [[nodiscard]] spdlog::logger& logger() noexcept { return *logger_; }

  /// Drains the queue once; `now_ns` is the loop time used to close rate-limit windows
  /// (the drain thread passes the latest event time plus the wall time since). Used by tests.
  void drain_once(std::int64_t now_ns);
  /// Flushes the spdlog logger (waits for the async queue to be written).
  void flush();
  /// Logs a warning for the events dropped and the lines lost since the last such line, unless
  /// one was written less than kLossReportPeriodNs before `steady_now_ns` (then they wait for
  /// the next call); `force` writes regardless of time (at stop). The drain thread calls it on
  /// every wake-up with the steady clock; tests pass the time.
  void report_losses(std::int64_t steady_now_ns, bool force = false);

  /// Counters (events_dropped read from the queue).
  [[nodiscard]] LogStats stats() const noexcept;

 private:
  void run();
  void log_event(const EventRecord& event);
  void log_summary(const RateLimitSummary& summary);

  LogConfig config_;
  EventQueue events_;
  RateLimiter limiter_;
  std::shared_ptr<spdlog::details::thread_pool> pool_;
  std::shared_ptr<spdlog::logger> logger_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> logged_{0};
  std::atomic<std::uint64_t> summaries_{0};
  std::atomic<std::uint64_t> suppressed_{0};
  std::int64_t last_event_ns_{0};
  std::uint64_t reported_dropped_{0};  // events dropped as of the last loss line
  std::uint64_t reported_lost_{0};     // lines lost as of the last loss line
  std::int64_t last_loss_report_ns_{0};
  bool have_loss_report_{false};
  std::atomic<std::uint64_t> loss_reports_{0};
  std::unordered_map<std::uint64_t, std::string> key_names_;  // key -> "code-name: text"
};

}  // namespace teleop::daemon
