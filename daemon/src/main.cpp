// teleopd: the teleoperation daemon. See docs/operation.md and docs/configuration.md.
//
//   teleopd [--config FILE] [--check-config] [--duration S] [--sim-time] [--log-level L]
//
// Threads: main (signals, then waits), the loop thread (runs start(), the cycle and shutdown();
// SCHED_FIFO only for the cycle: the blocking service steps, start-up, fault reset and shutdown,
// run at normal priority, see ServiceSupervision), the logger, the watchdog supervisor. With
// --sim-time everything that matters runs on the main thread on a simulated clock, as fast as
// possible.
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "teleop/daemon/config_loader.hpp"
#include "teleop/daemon/control_server.hpp"
#include "teleop/daemon/log_service.hpp"
#include "teleop/daemon/recorder.hpp"
#include "teleop/daemon/rt_setup.hpp"
#include "teleop/daemon/service_phase.hpp"
#include "teleop/daemon/service_supervision.hpp"
#include "teleop/daemon/stop_signals.hpp"
#include "teleop/daemon/systemd_notifier.hpp"
#include "teleop/daemon/systemd_watchdog.hpp"
#include "teleop/daemon/teleop_app.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"
#include "teleop/hal/core/clock.hpp"

#ifndef TELEOP_VERSION
#define TELEOP_VERSION "0.0.0"
#endif

namespace {

using namespace teleop;
using namespace teleop::daemon;

/// --log-level accepts the spellings of logging.level.
std::string check_log_level(const std::string& text) {
  return control::from_name(kLogLevelNames, text)
             ? std::string()
             : text + " not in {" + control::joined_names(kLogLevelNames) + "}";
}

LogConfig log_config_of(const DaemonConfig& cfg) {
  LogConfig lc;
  lc.level = cfg.logging.level;
  lc.rate_limit.burst = static_cast<std::uint32_t>(std::max(1, cfg.logging.rate_limit_per_s));
  lc.rate_limit.window_ns = cfg.logging.rate_limit_per_s > 0 ? 1'000'000'000 : 0;
  lc.sink = cfg.logging.target;
  return lc;
}

/// The --check-config summary: what would run, and the bus budget.
void print_summary(const DaemonConfig& cfg, std::ostream& os) {
  os << "configuration " << cfg.source_file << ": ok\n";
  os << "  loop: " << cfg.loop.rate_hz << " Hz, SCHED_FIFO " << cfg.loop.priority << ", cpu "
     << (cfg.loop.cpu < 0 ? std::string("any") : std::to_string(cfg.loop.cpu))
     << (cfg.loop.require_realtime ? ", real-time required" : "") << ", fault after "
     << cfg.loop.overrun_fault_after << " consecutive overruns\n";
  os << "  master: " << hal::to_string(cfg.master.hal.backend);
  if (cfg.master.hal.backend == hal::MasterBackend::kMock) {
    os << " (" << hal::to_string(cfg.master.hal.mock.scenario) << ")";
  }
  os << ", stale after " << cfg.master.hal.stale_age_ms << " ms, fault after "
     << cfg.master.stale_fault_ms << " ms\n";
  os << "  mapping: k = [" << cfg.mapping.k[0] << ", " << cfg.mapping.k[1] << ", "
     << cfg.mapping.k[2] << "], Kp = " << cfg.mapping.kp << ", Kd = " << cfg.mapping.kd
     << ", clutch button " << cfg.mapping.clutch_button << "\n";
  os << "  slave: " << cfg.slave.robot.name << " (" << cfg.slave.robot_source << ")\n";
  os << "  can: " << cfg.can.system.buses.size() << " bus(es), " << cfg.can.system.drives.size()
     << " drives" << (cfg.can.emulation.enabled ? ", emulated in-process" : "") << "\n";
  for (std::size_t i = 0; i < cfg.can.system.buses.size(); ++i) {
    const auto& b = cfg.can.system.buses[i];
    os << "    " << b.name << ": " << control::to_name(kBusBackendNames, cfg.can.bus_backends[i])
       << " " << b.interface << " at " << b.bitrate_bps << " bit/s\n";
  }
  char line[200];
  std::snprintf(
      line, sizeof(line),
      "  shutdown: at most %.1f s (quick stop %.1f s, disable %.1f s, master and exit "
      "%.1f s; TimeoutStopSec= should be at least this)\n",
      static_cast<double>(shutdown_bound_ms(cfg)) * 1e-3,
      static_cast<double>(step_bound_ms(cfg, ServiceStep::kQuickStop)) * 1e-3,
      static_cast<double>(step_bound_ms(cfg, ServiceStep::kDisable)) * 1e-3,
      static_cast<double>(remaining_shutdown_bound_ms(cfg, ServiceStep::kMasterStop)) * 1e-3);
  os << line;
  const hal::canopen::BudgetReport budget = hal::canopen::compute_bus_budget(cfg.can.system);
  os << "  bus budget:\n"
     << budget.message << (budget.message.empty() || budget.message.back() == '\n' ? "" : "\n");
}

/// Prints the end-of-run summary (the demo reads these lines).
void print_run_summary(const TeleopApp& app, const DaemonConfig& cfg, std::ostream& os) {
  const LoopStats s = app.timing().summary();
  const TrackingStats& tr = app.tracking();
  char line[256];
  std::snprintf(line, sizeof(line),
                "summary: following %.3f s; tracking error (measured) rms %.4f mm max %.4f mm; "
                "(command) rms %.5f mm max %.5f mm\n",
                static_cast<double>(tr.samples) * s.period_us * 1e-6, tr.measured_rms() * 1e3,
                tr.measured_max * 1e3, tr.command_rms() * 1e3, tr.command_max * 1e3);
  os << line;
  std::snprintf(line, sizeof(line),
                "summary: loop %llu cycles; wake-up latency p50 %.1f us p99 %.1f us max %.1f us; "
                "compute p50 %.1f us p99 %.1f us max %.1f us; overruns %llu\n",
                static_cast<unsigned long long>(s.cycles), s.wake_latency.p50_us,
                s.wake_latency.p99_us, s.wake_latency.max_us, s.compute.p50_us, s.compute.p99_us,
                s.compute.max_us, static_cast<unsigned long long>(s.overruns));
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

struct Options {
  std::string config;
  std::string record;
  bool check_config{false};
  double duration_s{0.0};
  bool sim_time{false};
  std::string log_level;
};

int run_daemon(const DaemonConfig& cfg, const Options& opt) {
  LogService log(log_config_of(cfg));
  log.start();
  auto& logger = log.logger();
  SystemdNotifier notifier;
  std::unique_ptr<hal::Clock> clock;
  if (opt.sim_time) {
    clock = std::make_unique<hal::SimClock>(1'000'000'000);
  } else {
    clock = std::make_unique<hal::MonotonicClock>();
  }
  int exit_code = 0;
  std::unique_ptr<TeleopApp> app;
  try {
    app = std::make_unique<TeleopApp>(cfg, *clock, log.events());
  } catch (const std::exception& e) {
    std::cerr << "teleopd: cannot start: " << e.what() << "\n";
    log.stop();
    return 1;
  }
  app->set_message_sink([&logger](Severity severity, const std::string& text) {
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
  RecorderConfig recorder_config;
  recorder_config.decimation = cfg.recording.decimation;
  Recorder recorder(recorder_config);
  RecorderSink sink(recorder);
  app->set_telemetry_sink(&sink);
  const std::string record_file = !opt.record.empty()     ? opt.record
                                  : cfg.recording.enabled ? cfg.recording.path
                                                          : std::string();
  if (!record_file.empty()) {
    try {
      logger.info("recording to {}", recorder.start(record_file));
    } catch (const std::exception& e) {
      logger.error("cannot record: {}", e.what());
    }
  }
  std::unique_ptr<ControlServer> server;
  if (cfg.control_socket.enabled && !opt.sim_time) {
    ControlServerConfig sc;
    sc.socket_path = cfg.control_socket.path;
    sc.mode = static_cast<mode_t>(cfg.control_socket.mode);
    server = std::make_unique<ControlServer>(sc, app->commands(), app->status(), &recorder);
    try {
      server->start();
      logger.info("control socket {}", sc.socket_path);
    } catch (const std::exception& e) {
      // Not safety-relevant: the daemon runs without it (teleopctl will not connect).
      logger.error("control socket not available: {}", e.what());
      server.reset();
    }
  }
  const hal::MonotonicClock service_clock;
  ServiceProgress progress(opt.sim_time ? *clock : static_cast<const hal::Clock&>(service_clock));
  ServiceSupervision supervision(cfg, notifier, progress,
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
      std::cerr << "teleopd: start-up failed: " << e.what() << "\n";
      exit_code = 1;
      supervision.begin_stop("start-up failed, stopping the drives that started");
      app->shutdown();
      supervision.begin_step(ServiceStep::kExit);
      return;
    }
    supervision.end_steps();
    notifier.ready("ready: drives enabled");
    watchdog.start();
    app->run(stop_flag(), opt.duration_s);
    exit_code = report_stop_signal(logger);
    // The stop begins: STOPPING=1 at once; the supervisor keeps the watchdog fed through every
    // shutdown step within its bound (systemd re-arms its watchdog on each WATCHDOG=1, also
    // after SIGTERM), and EXTEND_TIMEOUT_USEC= covers a bound beyond TimeoutStopSec=.
    supervision.begin_stop(stop_flag().load(std::memory_order_acquire) ? "signal received"
                                                                       : "run time over");
    app->shutdown();
    supervision.begin_step(ServiceStep::kExit);
  };

  if (opt.sim_time) {
    body();
  } else {
    std::thread loop_thread([&]() {
      const RtSetupResult rt = apply_realtime(cfg.loop);
      for (const std::string& w : rt.warnings) {
        logger.warn("real-time: {}", w);
      }
      if (!rt.complete() && cfg.loop.require_realtime) {
        logger.critical("loop.require_realtime is set and real-time set-up failed; not starting");
        std::cerr << "teleopd: real-time set-up failed and loop.require_realtime is set\n";
        exit_code = 1;
        return;
      }
      if (rt.sched_fifo) {
        supervision.use_realtime();
        watchdog.set_fifo_priority(std::min(cfg.loop.priority + 1, 99));
      }
      body();
    });
    loop_thread.join();
  }
  watchdog.stop();
  if (server) {
    server->stop();
  }
  if (recorder.active()) {
    const RecorderStatus rs = recorder.stop();
    std::cout << "recording: " << rs.path << " (" << rs.rows_written << " rows, " << rs.dropped
              << " dropped)\n";
  }
  print_run_summary(*app, cfg, std::cout);
  const WatchdogStats ws = watchdog.stats();
  std::cout << "summary: watchdog: " << ws.pets << " pets (" << ws.shutdown_pets
            << " fed during the stop, " << ws.service_pets - ws.shutdown_pets
            << " during fault resets), " << ws.stalls << " stalled checks\n";
  app.reset();
  log.stop();
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"teleopd - real-time master-slave teleoperation daemon"};
  Options opt;
  cli.add_option("-c,--config", opt.config,
                 "configuration file (default: /etc/teleopd/teleopd.yaml if present, else the "
                 "installed one, else the source tree's config/teleopd.yaml)");
  cli.add_flag("-t,--check-config", opt.check_config,
               "validate the configuration, print a summary and the bus budget, exit 0 or 1");
  cli.add_option("-d,--duration", opt.duration_s, "run for S seconds, then stop cleanly")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("-r,--record", opt.record,
                 "record per-cycle telemetry to this CSV file (docs/recording.md)");
  cli.add_flag("--sim-time", opt.sim_time,
               "run the same loop on a simulated clock, as fast as possible, deterministic");
  cli.add_option("--log-level", opt.log_level, "override logging.level")
      ->check(CLI::Validator(check_log_level, "LEVEL"));
  cli.set_version_flag("-V,--version", std::string("teleopd ") + TELEOP_VERSION);
  CLI11_PARSE(cli, argc, argv);

  if (opt.config.empty()) {
    opt.config = default_config_path();
  }
  DaemonConfig cfg;
  try {
    cfg = load_config(opt.config);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    std::cerr << "teleopd: configuration " << opt.config << " is not valid (" << e.issues().size()
              << " problem" << (e.issues().size() == 1 ? "" : "s") << ")\n";
    return 1;
  }
  if (!opt.log_level.empty()) {
    cfg.logging.level = control::from_name(kLogLevelNames, opt.log_level).value_or(Severity::kInfo);
  }
  if (opt.check_config) {
    print_summary(cfg, std::cout);
    return 0;
  }
  if (!install_signal_handlers()) {
    std::perror("teleopd: sigaction");
    return 1;
  }
  if (opt.sim_time && opt.duration_s <= 0.0) {
    std::cerr << "teleopd: --sim-time needs --duration (it runs as fast as possible)\n";
    return 1;
  }
  return run_daemon(cfg, opt);
}
