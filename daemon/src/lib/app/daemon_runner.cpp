// DaemonRunner: teleopd's process wiring (see daemon_runner.hpp).
#include "teleop/daemon/app/daemon_runner.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "run_summary.hpp"
#include "teleop/daemon/app/teleop_app.hpp"
#include "teleop/daemon/loop/rt_setup.hpp"
#include "teleop/daemon/loop/stop_signals.hpp"
#include "teleop/daemon/services/control_server.hpp"
#include "teleop/daemon/services/log_service.hpp"
#include "teleop/daemon/services/recorder.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/daemon/services/service_supervision.hpp"
#include "teleop/daemon/services/systemd_notifier.hpp"
#include "teleop/daemon/services/systemd_watchdog.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::daemon {
namespace {

LogConfig log_config_of(const DaemonConfig& cfg) {
  LogConfig lc;
  lc.level = cfg.logging.level;
  lc.rate_limit.burst = static_cast<std::uint32_t>(std::max(1, cfg.logging.rate_limit_per_s));
  lc.rate_limit.window_ns = cfg.logging.rate_limit_per_s > 0 ? 1'000'000'000 : 0;
  lc.sink = cfg.logging.target;
  return lc;
}

/// The application's non-RT messages go to the journal/console logger at their severity.
void route_messages(TeleopApp& app, spdlog::logger& logger) {
  app.set_message_sink([&logger](Severity severity, const std::string& text) {
    switch (severity) {
      case Severity::kDebug:
        logger.debug("{}", text);
        break;
      case Severity::kInfo:
        logger.info("{}", text);
        break;
      case Severity::kWarning:
        logger.warn("{}", text);
        break;
      case Severity::kError:
        logger.error("{}", text);
        break;
      case Severity::kCritical:
        logger.critical("{}", text);
        break;
    }
  });
}

/// Hands the loop's telemetry to the recorder only while it records.
class RecorderSink final : public TelemetrySink {
 public:
  explicit RecorderSink(Recorder& recorder) : recorder_(recorder) {}
  void push(const TelemetryRecord& record) noexcept override {
    if (recorder_.active()) {
      (void)recorder_.push(record);
    }
  }

 private:
  Recorder& recorder_;
};

/// The control socket, or null when it cannot be opened: not safety-relevant, the daemon runs
/// without it (teleopctl will not connect) and says why.
std::unique_ptr<ControlServer> open_control_socket(const DaemonConfig& cfg, TeleopApp& app,
                                                   Recorder& recorder, spdlog::logger& logger,
                                                   ControlServer::StatusExtra extra) {
  ControlServerConfig sc;
  sc.socket_path = cfg.control_socket.path;
  sc.mode = static_cast<mode_t>(cfg.control_socket.mode);
  sc.workspace_min_m = cfg.slave.workspace.min_m;  // fixture requests are checked against it
  sc.workspace_max_m = cfg.slave.workspace.max_m;
  const ControlSocketConfig& k = cfg.control_socket;
  sc.max_clients = static_cast<std::size_t>(k.max_clients);
  sc.max_clients_per_peer = static_cast<std::size_t>(k.max_clients_per_peer);
  sc.ack_timeout = std::chrono::milliseconds(k.ack_timeout_ms);
  sc.reset_timeout = std::chrono::milliseconds(k.reset_timeout_ms);
  sc.idle_timeout = std::chrono::milliseconds(k.idle_timeout_ms);
  sc.operator_group = k.operator_group;
  sc.record_while_following = k.record_while_following;
  // Who commanded what, every refusal, eviction and timeout: to the journal.
  auto journal = [&logger](Severity severity, const std::string& text) {
    static constexpr std::array<spdlog::level::level_enum, 5> kLevels{
        spdlog::level::debug, spdlog::level::info, spdlog::level::warn, spdlog::level::err,
        spdlog::level::critical};
    logger.log(kLevels.at(static_cast<std::size_t>(severity)), "{}", text);
  };
  auto server = std::make_unique<ControlServer>(sc, app.commands(), app.status(), &recorder,
                                                std::move(extra), journal);
  try {
    server->start();
    logger.info("control socket {}", sc.socket_path);
  } catch (const std::exception& e) {
    logger.error("control socket not available: {}", e.what());
    return nullptr;
  }
  return server;
}

/// The run's clock: simulated (as fast as the machine allows) or the monotonic clock.
std::unique_ptr<hal::Clock> make_clock(bool sim_time) {
  if (sim_time) {
    return std::make_unique<hal::SimClock>(1'000'000'000);
  }
  return std::make_unique<hal::MonotonicClock>();
}

/// The recorder's settings: `recording:` (every recording: --record, YAML, socket), lossless in
/// simulated time (no deadline: the loop waits for the writer rather than drop a row), its notices
/// to the journal when they happen (write errors, drops, stalls, caps; docs/recording.md).
RecorderConfig recorder_config_of(const DaemonConfig& cfg, bool sim_time, spdlog::logger& logger) {
  RecorderConfig rc;
  rc.decimation = cfg.recording.decimation;
  rc.lossless = sim_time;
  rc.max_bytes = cfg.recording.max_bytes;
  rc.max_duration_s = cfg.recording.max_duration_s;
  rc.on_notice = [&logger](Severity severity, const std::string& text) {
    logger.log(severity >= Severity::kError     ? spdlog::level::err
               : severity == Severity::kWarning ? spdlog::level::warn
                                                : spdlog::level::info,
               "{}", text);
  };
  return rc;
}

/// Starts the recording asked for by --record, or else by `recording.enabled`; a failure is
/// logged, the run goes on without it.
void start_configured_recording(Recorder& recorder, const DaemonConfig& cfg,
                                const RunOptions& options, spdlog::logger& logger) {
  const std::string record_file = !options.record.empty() ? options.record
                                  : cfg.recording.enabled ? cfg.recording.path
                                                          : std::string();
  if (record_file.empty()) {
    return;
  }
  try {
    logger.info("recording to {}", recorder.start(record_file));
  } catch (const std::exception& e) {
    logger.error("cannot record: {}", e.what());
  }
}

/// The journal's losses in the status reply (teleopctl status prints them).
ControlServer::StatusExtra log_counters_of(const LogService& log) {
  return [&log] {
    const LogStats ls = log.stats();
    return nlohmann::json{{"log",
                           {{"events_logged", ls.events_logged},
                            {"events_suppressed", ls.events_suppressed},
                            {"events_dropped", ls.events_dropped},
                            {"lines_lost", ls.lines_lost},
                            {"summaries", ls.summaries}}}};
  };
}

/// What the loop thread (or, with --sim-time, the main thread) needs for start-up, the cycle and
/// the shutdown.
struct RunContext {
  TeleopApp& app;
  ServiceSupervision& supervision;
  SystemdNotifier& notifier;
  WatchdogSupervisor& watchdog;
  spdlog::logger& logger;
  std::ostream& err;
  double duration_s;
};

/// Start-up, the cycle until the stop flag or the duration, the shutdown. The service steps
/// (start-up, fault reset, shutdown) run at normal priority, the cycle at SCHED_FIFO
/// (ServiceSupervision). Returns the exit code: 1 when start-up failed, else the stop signal's.
int run_app(const RunContext& r) {
  r.supervision.begin_step(ServiceStep::kStartUp);
  try {
    r.app.start();
  } catch (const std::exception& e) {
    r.err << "teleopd: start-up failed: " << e.what() << "\n";
    r.supervision.begin_stop("start-up failed, stopping the drives that started");
    r.app.shutdown();
    r.supervision.begin_step(ServiceStep::kExit);
    return 1;
  }
  r.supervision.end_steps();
  r.notifier.ready("ready: drives enabled");
  r.watchdog.start();
  r.app.run(stop_flag(), r.duration_s);
  const int exit_code = report_stop_signal(r.logger);
  // The stop begins: STOPPING=1 at once; the supervisor keeps the watchdog fed through every
  // shutdown step within its bound (systemd re-arms its watchdog on each WATCHDOG=1, also
  // after SIGTERM), and EXTEND_TIMEOUT_USEC= covers a bound beyond TimeoutStopSec=.
  r.supervision.begin_stop(stop_flag().load(std::memory_order_acquire) ? "signal received"
                                                                       : "run time over");
  r.app.shutdown();
  r.supervision.begin_step(ServiceStep::kExit);
  return exit_code;
}

/// run_app() on a loop thread with the real-time set-up of `loop:`; returns its exit code, or 1
/// when the set-up failed and `loop.require_realtime` is set (nothing started then).
int run_app_on_loop_thread(const RunContext& r, const LoopConfig& loop) {
  int exit_code = 0;
  std::thread loop_thread([&]() {
    const RtSetupResult rt = apply_realtime(loop);
    for (const std::string& w : rt.warnings) {
      r.logger.warn("real-time: {}", w);
    }
    if (!rt.complete() && loop.require_realtime) {
      r.logger.critical("loop.require_realtime is set and real-time set-up failed; not starting");
      r.err << "teleopd: real-time set-up failed and loop.require_realtime is set\n";
      exit_code = 1;
      return;
    }
    if (rt.sched_fifo) {
      r.supervision.use_realtime();
      r.watchdog.set_fifo_priority(std::min(loop.priority + 1, 99));
    }
    exit_code = run_app(r);
  });
  loop_thread.join();
  return exit_code;
}

}  // namespace

DaemonRunner::DaemonRunner(const DaemonConfig& cfg, RunOptions options, std::ostream& out,
                           std::ostream& err)
    : cfg_(cfg), options_(std::move(options)), out_(out), err_(err) {}

int DaemonRunner::run() {
  LogService log(log_config_of(cfg_));
  log.start();
  auto& logger = log.logger();
  SystemdNotifier notifier;
  const std::unique_ptr<hal::Clock> clock = make_clock(options_.sim_time);
  std::unique_ptr<TeleopApp> app;
  try {
    app = std::make_unique<TeleopApp>(cfg_, *clock, log.events());
  } catch (const std::exception& e) {
    err_ << "teleopd: cannot start: " << e.what() << "\n";
    log.stop();
    return 1;
  }
  route_messages(*app, logger);
  const RecorderConfig recorder_config = recorder_config_of(cfg_, options_.sim_time, logger);
  Recorder recorder(recorder_config);
  RecorderSink sink(recorder);
  app->set_telemetry_sink(&sink);
  start_configured_recording(recorder, cfg_, options_, logger);
  std::unique_ptr<ControlServer> server;
  if (cfg_.control_socket.enabled && !options_.sim_time) {
    server = open_control_socket(cfg_, *app, recorder, logger, log_counters_of(log));
  }
  const hal::MonotonicClock service_clock;
  ServiceProgress progress(options_.sim_time ? *clock
                                             : static_cast<const hal::Clock&>(service_clock));
  ServiceSupervision supervision(cfg_, notifier, progress,
                                 [&logger](const std::string& w) { logger.warn("{}", w); });
  app->set_service_listener(&supervision);
  WatchdogSupervisor watchdog(notifier, app->cycle_counter(), [&app]() {
    const StatusSnapshot s = app->status().load();
    return std::string(to_string(s.state)) +
           (fixed_text(s.reason).empty() ? "" : ": " + std::string(fixed_text(s.reason)));
  });
  watchdog.set_service_progress(&progress);

  const RunContext context{.app = *app,
                           .supervision = supervision,
                           .notifier = notifier,
                           .watchdog = watchdog,
                           .logger = logger,
                           .err = err_,
                           .duration_s = options_.duration_s};
  const int exit_code =
      options_.sim_time ? run_app(context) : run_app_on_loop_thread(context, cfg_.loop);
  watchdog.stop();
  if (server) {
    server->stop();
  }
  const bool recording = recorder.active();
  print_recording_summary(recorder.stop(), recording, recorder_config.lossless, out_);
  print_run_summary(*app, cfg_, out_);
  print_watchdog_summary(watchdog.stats(), out_);
  app.reset();
  log.stop();
  return exit_code;
}

}  // namespace teleop::daemon
