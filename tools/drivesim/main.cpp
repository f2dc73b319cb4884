// drivesim: emulates CiA 402 drives (CSP) on SocketCAN interfaces, for HIL tests and bench use.
//
//   drivesim --bus vcan0:1,2,3 --bus vcan1:4,5,6 [--lag-ms 2] [--fault 2:fault=0x2310@3.5] [--log]
//            [--slow-stop-ms N] [--stall-report-ms N]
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

#include "teleop/hal/can/socketcan_channel.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/drive_simulator.hpp"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_usr1{0};
extern "C" void on_usr1(int /*sig*/) {
  g_usr1.fetch_add(1);
}
extern "C" void on_signal(int /*sig*/) {
  g_stop.store(true);
}

/// The emulator's own timing, for telling a stalled emulator from a late consumer: the longest gap
/// between two iterations of the loop (how long it did not run) and, per bus, the longest gap
/// between two heartbeats it sent (CLOCK_MONOTONIC, the clock of teleopd's log stamps).
struct TimingStats {
  teleop::hal::TimeNs last_loop_ns{-1};
  teleop::hal::TimeNs max_loop_gap_ns{0};
  teleop::hal::TimeNs max_loop_gap_at_ns{0};
};

/// Heartbeat producer statistics of one bus (every node on it).
struct HeartbeatStats {
  std::array<teleop::hal::TimeNs, 128> last_ns{};  ///< per node, 0 = none sent yet
  teleop::hal::TimeNs max_gap_ns{0};
  teleop::hal::TimeNs max_gap_at_ns{0};
  int max_gap_node{0};
  std::uint64_t sent{0};
};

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

}  // namespace

int main(int argc, char** argv) {
  using teleop::hal::sim::DriveParams;
  using teleop::hal::sim::DriveSimulator;
  CLI::App app{"drivesim: CiA 402 drive emulator (CSP) on SocketCAN"};
  std::vector<std::string> bus_texts;
  std::vector<std::string> fault_texts;
  teleop::hal::sim::MotorParams motor{};
  double lag_ms = motor.lag_time_constant_s * 1e3;
  bool log = false;
  int rt_priority = 0;
  double duration_s = 0.0;
  int period_us = 1000;
  double boot_delay_ms = 2.0;
  int slow_stop_ms = 0;
  int stall_report_ms = 0;
  app.add_option("--bus", bus_texts, "IFACE:NODE[,NODE...] (repeatable), e.g. vcan0:1,2,3")
      ->required();
  app.add_option("--delay-cycles", motor.delay_cycles, "motor transport delay [SYNC cycles]");
  app.add_option("--lag-ms", lag_ms, "motor first-order lag time constant [ms]");
  app.add_option("--max-velocity", motor.max_velocity_counts_s, "motor velocity limit [counts/s]");
  app.add_option("--initial-position", motor.initial_position, "position at power-on [counts]");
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
    motor.lag_time_constant_s = lag_ms * 1e-3;
    if (rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        std::fprintf(stderr,
                     "drivesim: SCHED_FIFO %d refused: %s (run as root or with "
                     "CAP_SYS_NICE, or drop --rt-priority)\n",
                     rt_priority, std::strerror(errno));
        return 2;
      }
    }
    std::vector<std::unique_ptr<teleop::hal::SocketCanChannel>> channels;
    std::vector<std::unique_ptr<DriveSimulator>> sims;
    std::vector<pollfd> fds;
    std::vector<std::unique_ptr<HeartbeatStats>> hb_stats;
    TimingStats timing{};
    teleop::hal::MonotonicClock clock;
    for (const BusSpec& b : buses) {
      teleop::hal::SocketCanConfig cfg{};
      cfg.interface = b.interface;
      cfg.fd = teleop::hal::CanFdMode::kIfAvailable;  // FD RPDOs when the interface is FD
      channels.push_back(std::make_unique<teleop::hal::SocketCanChannel>(cfg));
      std::vector<DriveParams> drives;
      for (int node : b.nodes) {
        DriveParams p{};
        p.node = static_cast<std::uint8_t>(node);
        p.motor = motor;
        p.boot_delay_ns = static_cast<std::int64_t>(boot_delay_ms * 1e6);
        p.power_down_delay_ns = static_cast<std::int64_t>(slow_stop_ms) * 1'000'000;
        drives.push_back(p);
      }
      sims.push_back(std::make_unique<DriveSimulator>(*channels.back(), drives));
      hb_stats.push_back(std::make_unique<HeartbeatStats>());
      const std::string iface = b.interface;
      const teleop::hal::TimeNs t0 = clock.now_ns();
      sims.back()->set_log([iface, t0, log, st = hb_stats.back().get()](
                               const teleop::hal::CanFrame& f, bool tx, teleop::hal::TimeNs now) {
        if (log) {
          std::printf("(%.6f) %s %s\n", static_cast<double>(now - t0) * 1e-9, tx ? "TX" : "RX",
                      teleop::hal::sim::format_frame(iface, f).c_str());
        }
        if (!tx || f.extended || (f.id & 0x780U) != 0x700U || (f.id & 0x7FU) == 0) {
          return;  // only the heartbeats (and boot-ups) this emulator sent
        }
        // Gaps between two operational heartbeats only: a reset (boot-up, pre-operational)
        // between two daemon runs is not a late heartbeat.
        const std::uint32_t node = f.id & 0x7FU;
        ++st->sent;
        const teleop::hal::TimeNs last = st->last_ns[node];
        const bool operational = f.len == 1 && f.data[0] == 0x05U;
        st->last_ns[node] = operational ? now : 0;
        if (last == 0 || !operational) {
          return;
        }
        const teleop::hal::TimeNs gap = now - last;
        if (gap > st->max_gap_ns) {
          st->max_gap_ns = gap;
          st->max_gap_at_ns = now;
          st->max_gap_node = static_cast<int>(node);
        }
      });
      fds.push_back(pollfd{channels.back()->fd(), POLLIN, 0});
    }
    if (std::signal(SIGINT, on_signal) == SIG_ERR || std::signal(SIGTERM, on_signal) == SIG_ERR ||
        std::signal(SIGUSR1, on_usr1) == SIG_ERR) {
      std::fprintf(stderr, "drivesim: cannot install signal handlers\n");
      return 2;
    }
    const teleop::hal::TimeNs start = clock.now_ns();
    for (auto& s : sims) {
      s->start(start);
    }
    std::fprintf(stderr, "drivesim: %zu bus(es) up, emulating drives\n", sims.size());
    std::uint64_t loops = 0;
    std::uint64_t woken = 0;
    while (!g_stop.load()) {
      ++loops;
      const teleop::hal::TimeNs now = clock.now_ns();
      if (timing.last_loop_ns >= 0) {
        const teleop::hal::TimeNs gap = now - timing.last_loop_ns;
        if (gap > timing.max_loop_gap_ns) {
          timing.max_loop_gap_ns = gap;
          timing.max_loop_gap_at_ns = now;
        }
        if (stall_report_ms > 0 &&
            gap > static_cast<teleop::hal::TimeNs>(stall_report_ms) * 1'000'000) {
          std::fprintf(stderr, "drivesim: did not run for %.1f ms (until t=%.3f s)\n",
                       static_cast<double>(gap) * 1e-6, static_cast<double>(now) * 1e-9);
        }
      }
      timing.last_loop_ns = now;
      const double t = static_cast<double>(now - start) * 1e-9;
      if (duration_s > 0.0 && t >= duration_s) {
        break;
      }
      const bool usr1 = g_usr1.exchange(0) > 0;
      for (FaultSpec& f : faults) {
        if (!f.done && (f.at_s < 0.0 ? usr1 : t >= f.at_s)) {
          f.done = true;
          for (auto& s : sims) {
            if (auto* d = s->drive(static_cast<std::uint8_t>(f.node))) {
              apply_fault(*d, f);
              std::fprintf(stderr, "drivesim: injected %s on node %d at %.3f s\n", f.kind.c_str(),
                           f.node, t);
            }
          }
        }
      }
      for (auto& s : sims) {
        s->poll(now);
      }
      if (log) {
        (void)std::fflush(stdout);
      }
      timespec ts{0, static_cast<long>(period_us) * 1000};
      const int ready = ppoll(fds.data(), fds.size(), &ts, nullptr);
      if (ready < 0 && errno != EINTR) {
        std::fprintf(stderr, "drivesim: ppoll failed: %s\n", std::strerror(errno));
        return 1;
      }
      woken += ready > 0 ? 1U : 0U;
    }
    std::fprintf(stderr, "drivesim: stopped after %llu polls (%llu woken by frames)",
                 static_cast<unsigned long long>(loops), static_cast<unsigned long long>(woken));
    for (std::size_t i = 0; i < sims.size(); ++i) {
      const teleop::hal::CanCounters c = channels[i]->counters();
      std::fprintf(stderr, "; %s: %llu frames in, %llu out, %llu refused",
                   std::string(channels[i]->name()).c_str(),
                   static_cast<unsigned long long>(c.received),
                   static_cast<unsigned long long>(c.sent),
                   static_cast<unsigned long long>(sims[i]->send_failures()));
      const HeartbeatStats& h = *hb_stats[i];
      std::fprintf(stderr, ", %llu heartbeats, longest gap %.1f ms (node %d, until t=%.3f s)",
                   static_cast<unsigned long long>(h.sent),
                   static_cast<double>(h.max_gap_ns) * 1e-6, h.max_gap_node,
                   static_cast<double>(h.max_gap_at_ns) * 1e-9);
    }
    std::fprintf(stderr, "; longest time not running %.1f ms (until t=%.3f s)\n",
                 static_cast<double>(timing.max_loop_gap_ns) * 1e-6,
                 static_cast<double>(timing.max_loop_gap_at_ns) * 1e-9);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drivesim: %s\n", e.what());
    return 1;
  }
}
