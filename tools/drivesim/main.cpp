// drivesim: emulates CiA 402 drives (CSP) on SocketCAN interfaces, for HIL tests and bench use.
//
//   drivesim --bus vcan0:1,2,3 --bus vcan1:4,5,6 [--lag-ms 1] [--fault 2:fault=0x2310@3.5] [--log]
//            [--slow-stop-ms N] [--stall-report-ms N]
//
// The motor options (motor_options.hpp) fill the servo model teleopd's in-process emulation uses,
// with its defaults (control::ServoPlantParams).
//
// Faults (NODE:KIND[=ARG][@SECONDS after start | @usr1 = on SIGUSR1]): mute, fault[=EMCY code],
// following (motor stalls, a real following error develops), drop=N (every N-th TPDO), tpdo-length
// (TPDOs one byte too long).
#include <poll.h>
#include <sched.h>

#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "motor_options.hpp"
#include "run_stats.hpp"
#include "teleop/hal/can/socketcan_channel.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/drive_simulator.hpp"

namespace {

using teleop::tools::HeartbeatStats;
using teleop::tools::note_heartbeat;
using teleop::tools::note_loop_gap;
using teleop::tools::TimingStats;

std::atomic<bool> g_stop{false};
std::atomic<int> g_usr1{0};
extern "C" void on_usr1(int /*sig*/) {
  g_usr1.fetch_add(1);
}
extern "C" void on_signal(int /*sig*/) {
  g_stop.store(true);
}

struct BusSpec {
  std::string interface;
  std::vector<int> nodes;
};

struct FaultSpec {
  int node{0};
  std::string kind;
  std::string arg;
  double at_s{0.0};  ///< seconds after start; < 0: on SIGUSR1
  bool done{false};
};

BusSpec parse_bus(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0) {
    throw CLI::ValidationError("--bus", "expected IFACE:NODE[,NODE...], got '" + text + "'");
  }
  BusSpec spec{text.substr(0, colon), {}};
  std::string rest = text.substr(colon + 1);
  std::size_t pos = 0;
  while (pos <= rest.size()) {
    const auto comma = rest.find(',', pos);
    const std::string item =
        rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const int node = std::stoi(item);
    if (node < 1 || node > 127) {
      throw CLI::ValidationError("--bus", "node id " + item + " is outside 1..127");
    }
    spec.nodes.push_back(node);
    if (comma == std::string::npos) {
      break;
    }
    pos = comma + 1;
  }
  return spec;
}

FaultSpec parse_fault(const std::string& text) {
  FaultSpec f{};
  std::string s = text;
  const auto at = s.find('@');
  if (at != std::string::npos) {
    const std::string when = s.substr(at + 1);
    f.at_s = when == "usr1" ? -1.0 : std::stod(when);
    s = s.substr(0, at);
  }
  const auto colon = s.find(':');
  if (colon == std::string::npos) {
    throw CLI::ValidationError("--fault", "expected NODE:KIND[=ARG][@SECONDS], got '" + text + "'");
  }
  f.node = std::stoi(s.substr(0, colon));
  f.kind = s.substr(colon + 1);
  const auto eq = f.kind.find('=');
  if (eq != std::string::npos) {
    f.arg = f.kind.substr(eq + 1);
    f.kind = f.kind.substr(0, eq);
  }
  if (f.kind != "mute" && f.kind != "fault" && f.kind != "following" && f.kind != "drop" &&
      f.kind != "tpdo-length") {
    throw CLI::ValidationError("--fault", "unknown fault kind '" + f.kind +
                                              "' (mute, fault[=code], following, drop=N, "
                                              "tpdo-length)");
  }
  return f;
}

void apply_fault(teleop::hal::sim::EmulatedDrive& d, const FaultSpec& f) {
  if (f.kind == "mute") {
    d.set_mute(true);
  } else if (f.kind == "fault") {
    d.inject_fault(
        static_cast<std::uint16_t>(f.arg.empty() ? 0x1000 : std::stoul(f.arg, nullptr, 0)));
  } else if (f.kind == "following") {
    d.set_stalled(true);
  } else if (f.kind == "drop") {
    d.set_drop_every_nth_tpdo(f.arg.empty() ? 2 : std::stoi(f.arg));
  } else if (f.kind == "tpdo-length") {
    d.set_tpdo_wrong_length(true);
  }
}

/// SCHED_FIFO at `priority` for this process; false, with a message, when it is refused.
bool set_realtime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr,
                 "drivesim: SCHED_FIFO %d refused: %s (run as root or with "
                 "CAP_SYS_NICE, or drop --rt-priority)\n",
                 priority, std::strerror(errno));
    return false;
  }
  return true;
}

/// What every emulated drive shares: the motor options and the boot and stop delays.
struct DriveSettings {
  teleop::hal::sim::MotorParams motor{};
  double boot_delay_ms{2.0};  ///< power-on to boot-up message [ms]
  int slow_stop_ms{0};        ///< each stop transition shows this late in the statusword [ms]
};

/// One emulated bus: its channel, its drives and the heartbeats they sent.
struct EmulatedBus {
  std::unique_ptr<teleop::hal::SocketCanChannel> channel;
  std::unique_ptr<teleop::hal::sim::DriveSimulator> sim;
  std::unique_ptr<HeartbeatStats> heartbeats;
};

/// Opens bus `b` (CAN FD RPDOs when the interface is FD) with its drives; `log` prints every
/// frame received and sent.
EmulatedBus open_bus(const BusSpec& b, const DriveSettings& settings, bool log,
                     const teleop::hal::Clock& clock) {
  using teleop::hal::sim::DriveParams;
  EmulatedBus bus;
  teleop::hal::SocketCanConfig cfg{};
  cfg.interface = b.interface;
  cfg.fd = teleop::hal::CanFdMode::kIfAvailable;  // FD RPDOs when the interface is FD
  bus.channel = std::make_unique<teleop::hal::SocketCanChannel>(cfg);
  std::vector<DriveParams> drives;
  for (int node : b.nodes) {
    DriveParams p{};
    p.node = static_cast<std::uint8_t>(node);
    p.motor = settings.motor;
    p.boot_delay_ns = static_cast<std::int64_t>(settings.boot_delay_ms * 1e6);
    p.power_down_delay_ns = static_cast<std::int64_t>(settings.slow_stop_ms) * 1'000'000;
    drives.push_back(p);
  }
  bus.sim = std::make_unique<teleop::hal::sim::DriveSimulator>(*bus.channel, drives);
  bus.heartbeats = std::make_unique<HeartbeatStats>();
  const std::string iface = b.interface;
  const teleop::hal::TimeNs t0 = clock.now_ns();
  bus.sim->set_log([iface, t0, log, st = bus.heartbeats.get()](const teleop::hal::CanFrame& f,
                                                               bool tx, teleop::hal::TimeNs now) {
    if (log) {
      std::printf("(%.6f) %s %s\n", static_cast<double>(now - t0) * 1e-9, tx ? "TX" : "RX",
                  teleop::hal::sim::format_frame(iface, f).c_str());
    }
    note_heartbeat(*st, f, tx, now);
  });
  return bus;
}

/// Injects every fault not yet injected that is due at run time `t` [s] (or, for @usr1, when
/// SIGUSR1 came: `usr1`).
void inject_due_faults(std::vector<FaultSpec>& faults, const std::vector<EmulatedBus>& buses,
                       double t, bool usr1) {
  for (FaultSpec& f : faults) {
    if (f.done || !(f.at_s < 0.0 ? usr1 : t >= f.at_s)) {
      continue;
    }
    f.done = true;
    for (const EmulatedBus& b : buses) {
      if (auto* d = b.sim->drive(static_cast<std::uint8_t>(f.node))) {
        apply_fault(*d, f);
        std::fprintf(stderr, "drivesim: injected %s on node %d at %.3f s\n", f.kind.c_str(), f.node,
                     t);
      }
    }
  }
}

/// The line at exit: polls, and per bus the frames, refusals and heartbeat gaps, and the longest
/// time the emulator did not run.
void print_summary(const std::vector<EmulatedBus>& buses, const TimingStats& timing,
                   std::uint64_t loops, std::uint64_t woken) {
  std::fprintf(stderr, "drivesim: stopped after %llu polls (%llu woken by frames)",
               static_cast<unsigned long long>(loops), static_cast<unsigned long long>(woken));
  for (const EmulatedBus& b : buses) {
    const teleop::hal::CanCounters c = b.channel->counters();
    std::fprintf(stderr, "; %s: %llu frames in, %llu out, %llu refused",
                 std::string(b.channel->name()).c_str(),
                 static_cast<unsigned long long>(c.received),
                 static_cast<unsigned long long>(c.sent),
                 static_cast<unsigned long long>(b.sim->send_failures()));
    const HeartbeatStats& h = *b.heartbeats;
    std::fprintf(stderr, ", %llu heartbeats, longest gap %.1f ms (node %d, until t=%.3f s)",
                 static_cast<unsigned long long>(h.sent), static_cast<double>(h.max_gap_ns) * 1e-6,
                 h.max_gap_node, static_cast<double>(h.max_gap_at_ns) * 1e-9);
  }
  std::fprintf(stderr, "; longest time not running %.1f ms (until t=%.3f s)\n",
               static_cast<double>(timing.max_loop_gap_ns) * 1e-6,
               static_cast<double>(timing.max_loop_gap_at_ns) * 1e-9);
}

/// How the loop runs: --duration, --period-us, --stall-report-ms, --log.
struct LoopSettings {
  double duration_s{0.0};  ///< exit after this long (0 = until SIGTERM) [s]
  int period_us{1000};     ///< longest wait between two polls [µs]
  int stall_report_ms{0};  ///< report every gap in the loop longer than this (0 = none) [ms]
  bool log{false};         ///< the frames are printed: flush them every iteration
};

/// Starts the drives and polls them (and injects the faults when due) until SIGINT / SIGTERM or
/// the duration, then prints the summary. Returns the exit code: 0, or 1 when ppoll failed.
int run_emulation(std::vector<EmulatedBus>& buses, std::vector<FaultSpec>& faults,
                  const LoopSettings& settings, const teleop::hal::Clock& clock) {
  std::vector<pollfd> fds;
  fds.reserve(buses.size());
  for (const EmulatedBus& b : buses) {
    fds.push_back(pollfd{b.channel->fd(), POLLIN, 0});
  }
  const teleop::hal::TimeNs start = clock.now_ns();
  for (EmulatedBus& b : buses) {
    b.sim->start(start);
  }
  std::fprintf(stderr, "drivesim: %zu bus(es) up, emulating drives\n", buses.size());
  TimingStats timing{};
  std::uint64_t loops = 0;
  std::uint64_t woken = 0;
  while (!g_stop.load()) {
    ++loops;
    const teleop::hal::TimeNs now = clock.now_ns();
    note_loop_gap(timing, now, settings.stall_report_ms);
    const double t = static_cast<double>(now - start) * 1e-9;
    if (settings.duration_s > 0.0 && t >= settings.duration_s) {
      break;
    }
    inject_due_faults(faults, buses, t, g_usr1.exchange(0) > 0);
    for (EmulatedBus& b : buses) {
      b.sim->poll(now);
    }
    if (settings.log) {
      (void)std::fflush(stdout);
    }
    timespec ts{0, static_cast<long>(settings.period_us) * 1000};
    const int ready = ppoll(fds.data(), fds.size(), &ts, nullptr);
    if (ready < 0 && errno != EINTR) {
      std::fprintf(stderr, "drivesim: ppoll failed: %s\n", std::strerror(errno));
      return 1;
    }
    woken += ready > 0 ? 1U : 0U;
  }
  print_summary(buses, timing, loops, woken);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drivesim: CiA 402 drive emulator (CSP) on SocketCAN"};
  std::vector<std::string> bus_texts;
  std::vector<std::string> fault_texts;
  teleop::hal::sim::MotorParams motor{};
  bool log = false;
  int rt_priority = 0;
  double duration_s = 0.0;
  int period_us = 1000;
  double boot_delay_ms = 2.0;
  int slow_stop_ms = 0;
  int stall_report_ms = 0;
  app.add_option("--bus", bus_texts, "IFACE:NODE[,NODE...] (repeatable), e.g. vcan0:1,2,3")
      ->required();
  teleop::tools::add_motor_options(app, motor);
  app.add_option("--boot-delay-ms", boot_delay_ms, "power-on to boot-up message [ms]");
  app.add_option("--slow-stop-ms", slow_stop_ms,
                 "each transition out of operation enabled or quick stop active (quick stop, "
                 "shutdown, disable voltage) shows in the statusword only after this long [ms]")
      ->check(CLI::Range(0, 600'000));
  app.add_option("--fault", fault_texts,
                 "NODE:KIND[=ARG][@SECONDS|@usr1]: mute, fault[=EMCY code], following, drop=N, "
                 "tpdo-length (repeatable)");
  app.add_flag("--log", log, "print every frame received and sent (candump style) to stdout");
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority (0 = normal scheduling)");
  app.add_option("--duration", duration_s, "exit after this many seconds (0 = until SIGTERM)");
  app.add_option("--period-us", period_us, "longest wait between two polls [µs]");
  app.add_option("--stall-report-ms", stall_report_ms,
                 "print a line to stderr whenever the loop did not run for longer than this "
                 "(0 = only the longest, in the summary at exit) [ms]")
      ->check(CLI::Range(0, 600'000));
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<BusSpec> buses;
    buses.reserve(bus_texts.size());
    for (const auto& t : bus_texts) {
      buses.push_back(parse_bus(t));
    }
    std::vector<FaultSpec> faults;
    faults.reserve(fault_texts.size());
    for (const auto& t : fault_texts) {
      faults.push_back(parse_fault(t));
    }
    if (rt_priority > 0 && !set_realtime(rt_priority)) {
      return 2;
    }
    teleop::hal::MonotonicClock clock;
    const DriveSettings settings{motor, boot_delay_ms, slow_stop_ms};
    std::vector<EmulatedBus> emulated;
    emulated.reserve(buses.size());
    for (const BusSpec& b : buses) {
      emulated.push_back(open_bus(b, settings, log, clock));
    }
    if (std::signal(SIGINT, on_signal) == SIG_ERR || std::signal(SIGTERM, on_signal) == SIG_ERR ||
        std::signal(SIGUSR1, on_usr1) == SIG_ERR) {
      std::fprintf(stderr, "drivesim: cannot install signal handlers\n");
      return 2;
    }
    const LoopSettings loop_settings{duration_s, period_us, stall_report_ms, log};
    return run_emulation(emulated, faults, loop_settings, clock);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drivesim: %s\n", e.what());
    return 1;
  }
}
