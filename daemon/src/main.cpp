// teleopd: the teleoperation daemon. See docs/operation.md and docs/configuration.md.
//
//   teleopd [--config FILE] [--check-config] [--duration S] [--sim-time] [--log-level L]
//   teleopd --print-config-reference[=docs/configuration.md]
//
// This file parses the command line, loads and checks the configuration, installs the signal
// handlers and hands the run to DaemonRunner (daemon_runner.hpp: the threads and their wiring).
#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdio>
#include <iostream>
#include <optional>
#include <ostream>
#include <string>

#include "teleop/daemon/app/daemon_runner.hpp"
#include "teleop/daemon/config/config_loader.hpp"
#include "teleop/daemon/config/config_reference.hpp"
#include "teleop/daemon/config/log_sink.hpp"
#include "teleop/daemon/loop/stop_signals.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"
#include "teleop/hal/io/bounded_file.hpp"

#ifndef TELEOP_VERSION
#define TELEOP_VERSION "0.0.0"
#endif

namespace {

using namespace teleop;
using namespace teleop::daemon;

/// --log-level accepts the spellings of logging.level.
std::string check_log_level(const std::string& text) {
  return teleop::from_name(kLogLevelNames, text)
             ? std::string()
             : text + " not in {" + teleop::joined_names(kLogLevelNames) + "}";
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
     << ", clutch button " << cfg.mapping.clutch.button << "\n";
  os << "  slave: " << cfg.slave.robot.name << " ("
     << (cfg.slave.robot_file.empty() ? std::string("inline") : cfg.slave.robot_file) << ")\n";
  os << "  can: " << cfg.can.system.buses.size() << " bus(es), " << cfg.can.system.drives.size()
     << " drives" << (cfg.can.emulation.enabled ? ", emulated in-process" : "") << "\n";
  for (std::size_t i = 0; i < cfg.can.system.buses.size(); ++i) {
    const auto& b = cfg.can.system.buses[i];
    os << "    " << b.name << ": "
       << teleop::to_name(teleop::hal::kCanBackendNames, cfg.can.bus_backends[i]) << " "
       << b.interface << " at " << b.bitrate_bps << " bit/s\n";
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

/// --print-config-reference: the generated key tables (config_reference.hpp); with a file, that
/// file (docs/configuration.md) with its generated regions replaced. Exit 0, or 1 when the file
/// cannot be read or lacks a region.
int print_config_reference(const std::string& doc_path, std::ostream& out, std::ostream& err) {
  if (doc_path.empty()) {
    out << config_reference();
    return 0;
  }
  std::string doc;
  try {
    doc = hal::read_bounded_file(doc_path, std::size_t{1} << 20U);
  } catch (const hal::FileReadError& e) {
    err << "teleopd: " << doc_path << ": " << e.reason() << "\n";
    return 1;
  }
  std::string problem;
  const std::optional<std::string> updated = with_config_reference(doc, &problem);
  if (!updated) {
    err << "teleopd: " << doc_path << ": " << problem << "\n";
    return 1;
  }
  out << *updated;
  return 0;
}

struct Options {
  std::string config;
  std::string reference_doc;
  std::string record;
  bool check_config{false};
  double duration_s{0.0};
  bool sim_time{false};
  std::string log_level;
};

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
  cli.add_option("--print-config-reference", opt.reference_doc,
                 "print the key tables of docs/configuration.md, generated from the key table; "
                 "=FILE: print FILE with its generated tables replaced, exit")
      ->expected(0, 1);
  cli.set_version_flag("-V,--version", std::string("teleopd ") + TELEOP_VERSION);
  CLI11_PARSE(cli, argc, argv);
  if (cli.count("--print-config-reference") > 0) {
    return print_config_reference(opt.reference_doc, std::cout, std::cerr);
  }

  if (opt.config.empty()) {
    opt.config = default_config_path();
  }
  DaemonConfig cfg;
  try {
    LoadOptions load;
    load.sim_time =
        opt.sim_time;  // a sim_clock master is refused without it, also by --check-config
    cfg = load_config(opt.config, load);
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    std::cerr << "teleopd: configuration " << opt.config << " is not valid (" << e.issues().size()
              << " problem" << (e.issues().size() == 1 ? "" : "s") << ")\n";
    return 1;
  }
  if (!opt.log_level.empty()) {
    cfg.logging.level = teleop::from_name(kLogLevelNames, opt.log_level).value_or(Severity::kInfo);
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
  RunOptions run;
  run.record = opt.record;
  run.duration_s = opt.duration_s;
  run.sim_time = opt.sim_time;
  return DaemonRunner(cfg, run, std::cout, std::cerr).run();
}
