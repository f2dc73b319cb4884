// DaemonRunner: teleopd's process wiring (see daemon_runner.hpp).
#include "teleop/daemon/app/daemon_runner.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "teleop/daemon/services/control_server.hpp"
#include "teleop/daemon/services/log_service.hpp"
#include "teleop/daemon/services/recorder.hpp"
#include "teleop/daemon/loop/rt_setup.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/daemon/services/service_supervision.hpp"
#include "teleop/daemon/loop/stop_signals.hpp"
#include "teleop/daemon/services/systemd_notifier.hpp"
#include "teleop/daemon/services/systemd_watchdog.hpp"
#include "teleop/daemon/app/teleop_app.hpp"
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

/// Prints the end-of-run summary (the demo reads these lines).
void print_run_summary(const TeleopApp& app, const DaemonConfig& cfg, std::ostream& os) {
  const LoopStats s = app.timing().summary();
  const TrackingStats& tr = app.tracking();
  char line[256];
  std::snprintf(line, sizeof(line),
                "summary: following %.3f s; error vs the hand (raw master, scaled): measured rms "
                "%.4f mm max %.4f mm (%.4f mm after %.0f ms of each engagement), commanded rms "
                "%.4f mm max %.4f mm\n",
                static_cast<double>(tr.samples) * s.period_us * 1e-6, tr.hand_measured_rms() * 1e3,
                tr.hand_measured_max * 1e3, tr.hand_measured_settled_max * 1e3,
                kTrackingSettleS * 1e3, tr.hand_command_rms() * 1e3, tr.hand_command_max * 1e3);
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: tracking error vs the filtered master (control accuracy): measured rms "
                "%.4f mm max %.4f mm (settled %.4f mm); commanded (vs the predicted reference) "
                "rms %.5f mm max %.5f mm\n",
                tr.measured_rms() * 1e3, tr.measured_max * 1e3, tr.measured_settled_max * 1e3,
                tr.command_rms() * 1e3, tr.command_max * 1e3);
  os << line;
  const LatencyStatus& l = app.latency();
  std::snprintf(line, sizeof(line),
                "summary: servo latency identified %.2f ms%s (residual %.2g, %.2f s of motion); "
                "compensated %.2f ms (mode %s, configured %.2f ms)\n",
                l.identified_s * 1e3, l.identified_valid ? "" : " (not valid)", l.residual_rms,
                l.excitation_s, l.compensated_s * 1e3,
                std::string(teleop::to_name(kLatencyModeNames, l.mode)).c_str(),
                l.configured_s * 1e3);
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: loop %llu cycles; wake-up latency p50 %.1f us p99 %.1f us max %.1f us; "
                "compute p50 %.1f us p99 %.1f us max %.1f us; overruns %llu\n",
                static_cast<unsigned long long>(s.cycles), s.wake_latency.p50_us,
                s.wake_latency.p99_us, s.wake_latency.max_us, s.compute.p50_us, s.compute.p99_us,
                s.compute.max_us, static_cast<unsigned long long>(s.overruns));
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: master sample age at send p50 %.1f us p99 %.1f us max %.1f us (%llu "
                "cycles; sample timestamp to the targets leaving for the bus)\n",
                s.sample_age.p50_us, s.sample_age.p99_us, s.sample_age.max_us,
                static_cast<unsigned long long>(s.sample_age_count));
  os << line;
  os << "summary: bus load";
  for (std::size_t i = 0; i < cfg.can.system.buses.size(); ++i) {
    std::snprintf(line, sizeof(line), " %s %.1f %%", cfg.can.system.buses[i].interface.c_str(),
                  app.bus_load_percent(i));
    os << line;
  }
  os << "\n";
  const AppCounters& c = app.counters();
  os << "summary: engagements " << c.engagements << ", faults " << c.faults << ", limited cycles "
     << c.limited_cycles << ", near-singular cycles " << c.near_singular_cycles
     << ", tip-speed-limited cycles " << c.tip_speed_limited_cycles << ", final state "
     << to_string(app.state()) << "\n";
  // What kept the tool tip / the orientation from its demand (tip-first IK), with the last cause.
  for (const auto& [name, t] :
       {std::pair{"tip", app.tip_limit()}, std::pair{"orientation", app.orientation_limit()}}) {
    os << "summary: " << name << " limited in " << t.cycles << " cycles";
    if (t.joint >= 0) {
      os << " (last: " << limit_cause_text(t) << ")";
    }
    os << "\n";
  }
  const StatusSnapshot st = app.status().load();
  const FixtureStatus& f = st.fixtures;
  const HapticStatus& h = st.haptics;
  std::snprintf(
      line, sizeof(line),
      "summary: fixtures: axis %s, %u regions; in contact %llu cycles, guard acted in "
      "%llu; force %s: max %.3f N (clamp %.2f N, %llu cycles at it), passivity "
      "controller acted in %llu cycles, energy min %.3g mJ\n",
      std::string(teleop::to_name(control::kAxisModeNames, f.axis.mode)).c_str(),
      static_cast<unsigned>(f.region_count), static_cast<unsigned long long>(f.contact_cycles),
      static_cast<unsigned long long>(f.guarded_cycles), h.enabled ? "on" : "off", h.max_force_n,
      cfg.haptics.max_force_n, static_cast<unsigned long long>(h.clamped_cycles),
      static_cast<unsigned long long>(h.passivity_cycles), h.min_energy_j * 1e3);
  os << line;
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
  sc.workspace_min_m = cfg.slave.workspace_min_m;  // fixture requests are checked against it
  sc.workspace_max_m = cfg.slave.workspace_max_m;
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

}  // namespace

DaemonRunner::DaemonRunner(const DaemonConfig& cfg, RunOptions options, std::ostream& out,
                           std::ostream& err)
    : cfg_(cfg), options_(std::move(options)), out_(out), err_(err) {}

int DaemonRunner::run() {
  LogService log(log_config_of(cfg_));
  log.start();
  auto& logger = log.logger();
  SystemdNotifier notifier;
  std::unique_ptr<hal::Clock> clock;
  if (options_.sim_time) {
    clock = std::make_unique<hal::SimClock>(1'000'000'000);
  } else {
    clock = std::make_unique<hal::MonotonicClock>();
  }
  int exit_code = 0;
  std::unique_ptr<TeleopApp> app;
  try {
    app = std::make_unique<TeleopApp>(cfg_, *clock, log.events());
  } catch (const std::exception& e) {
    err_ << "teleopd: cannot start: " << e.what() << "\n";
    log.stop();
    return 1;
  }
  route_messages(*app, logger);
  RecorderConfig recorder_config;
  recorder_config.decimation = cfg_.recording.decimation;
  // Simulated time has no deadline: the loop waits for the writer rather than drop a row.
  recorder_config.lossless = options_.sim_time;
  recorder_config.max_bytes = cfg_.recording.max_bytes;  // every recording: --record, YAML, socket
  recorder_config.max_duration_s = cfg_.recording.max_duration_s;
  // Write errors, drops, stalls and caps reach the journal when they happen (docs/recording.md).
  recorder_config.on_notice = [&logger](Severity severity, const std::string& text) {
    logger.log(severity >= Severity::kError     ? spdlog::level::err
               : severity == Severity::kWarning ? spdlog::level::warn
                                                : spdlog::level::info,
               "{}", text);
  };
  Recorder recorder(recorder_config);
  RecorderSink sink(recorder);
  app->set_telemetry_sink(&sink);
  const std::string record_file = !options_.record.empty() ? options_.record
                                  : cfg_.recording.enabled ? cfg_.recording.path
                                                           : std::string();
  if (!record_file.empty()) {
    try {
      logger.info("recording to {}", recorder.start(record_file));
    } catch (const std::exception& e) {
      logger.error("cannot record: {}", e.what());
    }
  }
  std::unique_ptr<ControlServer> server;
  if (cfg_.control_socket.enabled && !options_.sim_time) {
    // The journal's losses in the status reply (teleopctl status prints them).
    auto log_counters = [&log] {
      const LogStats ls = log.stats();
      return nlohmann::json{{"log",
                             {{"events_logged", ls.events_logged},
                              {"events_suppressed", ls.events_suppressed},
                              {"events_dropped", ls.events_dropped},
                              {"lines_lost", ls.lines_lost},
                              {"summaries", ls.summaries}}}};
    };
    server = open_control_socket(cfg_, *app, recorder, logger, log_counters);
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

  // Runs on the loop thread (or the main thread with --sim-time). The service steps (start-up,
  // fault reset, shutdown) run at normal priority, the cycle at SCHED_FIFO (ServiceSupervision).
  auto body = [&]() {
    supervision.begin_step(ServiceStep::kStartUp);
    try {
      app->start();
    } catch (const std::exception& e) {
      err_ << "teleopd: start-up failed: " << e.what() << "\n";
      exit_code = 1;
      supervision.begin_stop("start-up failed, stopping the drives that started");
      app->shutdown();
      supervision.begin_step(ServiceStep::kExit);
      return;
    }
    supervision.end_steps();
    notifier.ready("ready: drives enabled");
    watchdog.start();
    app->run(stop_flag(), options_.duration_s);
    exit_code = report_stop_signal(logger);
    // The stop begins: STOPPING=1 at once; the supervisor keeps the watchdog fed through every
    // shutdown step within its bound (systemd re-arms its watchdog on each WATCHDOG=1, also
    // after SIGTERM), and EXTEND_TIMEOUT_USEC= covers a bound beyond TimeoutStopSec=.
    supervision.begin_stop(stop_flag().load(std::memory_order_acquire) ? "signal received"
                                                                       : "run time over");
    app->shutdown();
    supervision.begin_step(ServiceStep::kExit);
  };

  if (options_.sim_time) {
    body();
  } else {
    std::thread loop_thread([&]() {
      const RtSetupResult rt = apply_realtime(cfg_.loop);
      for (const std::string& w : rt.warnings) {
        logger.warn("real-time: {}", w);
      }
      if (!rt.complete() && cfg_.loop.require_realtime) {
        logger.critical("loop.require_realtime is set and real-time set-up failed; not starting");
        err_ << "teleopd: real-time set-up failed and loop.require_realtime is set\n";
        exit_code = 1;
        return;
      }
      if (rt.sched_fifo) {
        supervision.use_realtime();
        watchdog.set_fifo_priority(std::min(cfg_.loop.priority + 1, 99));
      }
      body();
    });
    loop_thread.join();
  }
  watchdog.stop();
  if (server) {
    server->stop();
  }
  const bool recording = recorder.active();
  const RecorderStatus rs = recorder.stop();
  // The recording of this run, and a failed, capped or stuck one too.
  if (recording || (rs.state != RecordingState::kOff && rs.state != RecordingState::kStopped)) {
    out_ << "recording: " << rs.path << " (" << rs.rows_written << " rows, " << rs.dropped
         << " dropped";
    if (recorder_config.lossless) {
      out_ << ", lossless: the loop waited for the writer " << rs.waits << " times";
    }
    out_ << ")";
    if (rs.error.empty() && rs.state != RecordingState::kStopped) {
      out_ << "; " << rs.state_text;  // e.g. "stopped: size cap 1024 MiB reached"
    }
    out_ << (rs.error.empty() ? "" : "; error: " + rs.error) << "\n";
  }
  print_run_summary(*app, cfg_, out_);
  const WatchdogStats ws = watchdog.stats();
  out_ << "summary: watchdog: " << ws.pets << " pets (" << ws.shutdown_pets
       << " fed during the stop, " << ws.service_pets - ws.shutdown_pets
       << " during fault resets), " << ws.stalls << " stalled checks\n";
  app.reset();
  log.stop();
  return exit_code;
}

}  // namespace teleop::daemon
