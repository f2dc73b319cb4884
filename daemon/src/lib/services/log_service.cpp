// spdlog async logger + event-drain thread (see log_service.hpp).
#include "teleop/daemon/services/log_service.hpp"

#include <spdlog/async.h>
#include <spdlog/async_logger.h>
#include <spdlog/fmt/fmt.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "teleop/daemon/config/config_error.hpp"

namespace teleop::daemon {
namespace {

spdlog::level::level_enum to_spdlog(Severity severity) noexcept {
  switch (severity) {
    case Severity::kDebug:
      return spdlog::level::debug;
    case Severity::kInfo:
      return spdlog::level::info;
    case Severity::kWarning:
      return spdlog::level::warn;
    case Severity::kError:
      return spdlog::level::err;
    case Severity::kCritical:
      return spdlog::level::critical;
  }
  return spdlog::level::info;
}

std::string hex_arg(double v) {
  if (!std::isfinite(v)) {
    return "nan";
  }
  return fmt::format("{:x}", static_cast<std::int64_t>(v));
}

std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool stderr_is_journal() noexcept {
  const char* env = std::getenv("JOURNAL_STREAM");  // NOLINT(concurrency-mt-unsafe)
  if (env == nullptr) {
    return false;
  }
  std::uintmax_t dev = 0;
  std::uintmax_t ino = 0;
  if (std::sscanf(env, "%" SCNuMAX ":%" SCNuMAX, &dev, &ino) != 2) {
    return false;
  }
  struct stat st {};
  if (fstat(2, &st) != 0) {
    return false;
  }
  return static_cast<std::uintmax_t>(st.st_dev) == dev &&
         static_cast<std::uintmax_t>(st.st_ino) == ino;
}

Severity parse_severity(const std::string& text) {
  if (text == "debug") {
    return Severity::kDebug;
  }
  if (text == "info") {
    return Severity::kInfo;
  }
  if (text == "warning" || text == "warn") {
    return Severity::kWarning;
  }
  if (text == "error") {
    return Severity::kError;
  }
  if (text == "critical") {
    return Severity::kCritical;
  }
  throw ConfigError({ConfigIssue{
      "", 0, 0, "",
      "log level '" + text + "' unknown; allowed: debug, info, warning, error, critical"}});
}

std::string format_event(const EventRecord& event) {
  const std::string_view text = event_text(event);
  const std::string_view tmpl = event_template(event.code);
  try {
    return fmt::format(fmt::runtime(tmpl), event.args[0], event.args[1], event.args[2],
                       event.args[3], text, hex_arg(event.args[0]), hex_arg(event.args[1]),
                       hex_arg(event.args[2]), hex_arg(event.args[3]));
  } catch (const fmt::format_error& e) {
    return fmt::format("{} (bad template: {}) {} {} {} {} {}", event_name(event.code), e.what(),
                       event.args[0], event.args[1], event.args[2], event.args[3], text);
  }
}

LogService::LogService(LogConfig config, std::shared_ptr<spdlog::sinks::sink> sink_override)
    : config_(std::move(config)), limiter_(config_.rate_limit) {
  std::shared_ptr<spdlog::sinks::sink> sink = std::move(sink_override);
  if (!sink) {
    const bool journal = config_.sink == LogSink::kJournal ||
                         (config_.sink == LogSink::kAuto && stderr_is_journal());
    if (journal) {
      sink = std::make_shared<spdlog::sinks::systemd_sink_mt>(config_.ident);
    } else {
      sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
      sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-8l%$ %v");
    }
  }
  pool_ = std::make_shared<spdlog::details::thread_pool>(
      std::max<std::size_t>(config_.queue_lines, 1), 1);
  logger_ = std::make_shared<spdlog::async_logger>(config_.ident, std::move(sink), pool_,
                                                   spdlog::async_overflow_policy::overrun_oldest);
  logger_->set_level(to_spdlog(config_.level));
  logger_->flush_on(spdlog::level::warn);
}

LogService::~LogService() {
  try {
    stop();
  } catch (...) {  // NOLINT(bugprone-empty-catch) a destructor must not throw
  }
}

void LogService::start() {
  if (running_.exchange(true)) {
    return;
  }
  thread_ = std::thread([this] { run(); });
}

void LogService::stop() {
  if (running_.exchange(false)) {
    thread_.join();
  }
  drain_once(last_event_ns_);
  RateLimitSummary summary;
  while (limiter_.next_pending(summary)) {
    log_summary(summary);
  }
  report_losses(steady_ns(), true);
  flush();
}

void LogService::run() {
  std::int64_t seen_at_steady = steady_ns();
  std::int64_t seen_event_ns = last_event_ns_;
  while (running_.load(std::memory_order_acquire)) {
    // Loop time advances with the events; between events, wall time keeps windows closing.
    if (last_event_ns_ != seen_event_ns) {
      seen_event_ns = last_event_ns_;
      seen_at_steady = steady_ns();
    }
    drain_once(seen_event_ns + (steady_ns() - seen_at_steady));
    report_losses(steady_ns());
    std::this_thread::sleep_for(config_.drain_period);
  }
}

void LogService::drain_once(std::int64_t now_ns) {
  EventRecord event;
  while (events_.pop(event)) {
    if (event.t_ns > last_event_ns_) {
      last_event_ns_ = event.t_ns;
    }
    const std::uint64_t key = rate_limit_key(event);
    const RateLimiter::Verdict verdict = limiter_.admit(key, event.t_ns);
    if (verdict.summary.suppressed > 0) {
      log_summary(verdict.summary);
    }
    if (verdict.pass) {
      if (key_names_.find(key) == key_names_.end()) {
        const std::string subject = rate_limit_subject(event);
        key_names_.emplace(
            key, subject.empty() ? fmt::format("{}: {}", event_name(event.code), event_text(event))
                                 : fmt::format("{}, {}: {}", event_name(event.code), subject,
                                               event_text(event)));
      }
      log_event(event);
    } else {
      suppressed_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  RateLimitSummary summary;
  const std::int64_t now = now_ns > last_event_ns_ ? now_ns : last_event_ns_;
  while (limiter_.next_expired(now, summary)) {
    log_summary(summary);
  }
}

void LogService::log_event(const EventRecord& event) {
  const double t_s = static_cast<double>(event.t_ns) * 1e-9;
  logger_->log(to_spdlog(event.severity), "[t={:.3f} s] {}", t_s, format_event(event));
  logged_.fetch_add(1, std::memory_order_relaxed);
}

void LogService::log_summary(const RateLimitSummary& summary) {
  const auto it = key_names_.find(summary.key);
  const std::string_view what = it == key_names_.end() ? std::string_view{"event"} : it->second;
  logger_->warn("last message ({}) repeated {} times in {:.1f} s (rate limited)", what,
                summary.suppressed, static_cast<double>(summary.window_ns) * 1e-9);
  summaries_.fetch_add(1, std::memory_order_relaxed);
}

void LogService::flush() {
  logger_->flush();
  // The async queue drains in the pool thread; wait (bounded) until it is empty.
  for (int i = 0; i < 1000 && pool_->queue_size() > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void LogService::report_losses(std::int64_t steady_now_ns, bool force) {
  const std::uint64_t dropped = events_.dropped();
  const std::uint64_t lost = pool_->overrun_counter();
  if (dropped == reported_dropped_ && lost == reported_lost_) {
    return;
  }
  if (!force && have_loss_report_ && steady_now_ns - last_loss_report_ns_ < kLossReportPeriodNs) {
    return;  // at most one loss line a second; these are counted into the next
  }
  if (dropped > reported_dropped_) {
    logger_->warn("log: {} events dropped (the loop's event queue was full; {} in all)",
                  dropped - reported_dropped_, dropped);
    loss_reports_.fetch_add(1, std::memory_order_relaxed);
  }
  if (lost > reported_lost_) {
    logger_->warn(
        "log: {} log lines lost (the log queue was full and overwrote its oldest lines: the "
        "journal or console did not keep up; {} in all)",
        lost - reported_lost_, lost);
    loss_reports_.fetch_add(1, std::memory_order_relaxed);
  }
  reported_dropped_ = dropped;
  reported_lost_ = lost;
  last_loss_report_ns_ = steady_now_ns;
  have_loss_report_ = true;
}

LogStats LogService::stats() const noexcept {
  LogStats s;
  s.events_logged = logged_.load(std::memory_order_relaxed);
  s.events_suppressed = suppressed_.load(std::memory_order_relaxed);
  s.events_dropped = events_.dropped();
  s.summaries = summaries_.load(std::memory_order_relaxed);
  s.lines_lost = pool_->overrun_counter();
  s.loss_reports = loss_reports_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace teleop::daemon
