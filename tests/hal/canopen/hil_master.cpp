// HIL test driver: the master side of the CANopen layer as its own process, against `drivesim` in
// another process, on vcan0/vcan1 inside user-mode Linux. Exit status 0 = pass.
//
//   canopen_hil_master --scenario track|heartbeat|emcy|following --drivesim PATH [--period-us P]
//
// Every period-dependent figure follows --period-us (default 1000 = 1 kHz): the loop period, the
// drives' SYNC / interpolation period (cycle_period_s → 0x1006, 0x60C2), cycle counts, trigger
// cycles, the lag and error bounds of the track check and the bus budget compared with canbusload.
//
// track:     configure + enable 6 drives on two buses, CSP for 5 s following a sine per joint;
//            measured positions must track the targets within the plant's lag; the bus load
//            measured by `canbusload` [bit/s] must agree with compute_bus_budget within 10 %.
// heartbeat: kill drivesim; each drive's heartbeat loss must be reported within the timeout plus
//            one cycle (plus that cycle's measured wake-up lateness).
// emcy:      drivesim raises EMCY 0x2310 on node 5 (SIGUSR1): the master reports kEmcy with that
//            code and the drive fault.
// following: drivesim stalls node 2's motor (SIGUSR1): the master reports kFollowingError.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "hil_track_judge.hpp"
#include "teleop/hal/can/can_bit_timing.hpp"
#include "teleop/hal/can/socketcan_channel.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/core/clock.hpp"

namespace co = teleop::hal::canopen;
using teleop::hal::TimeNs;

namespace {

pid_t spawn(const std::vector<std::string>& args, int stdout_fd = -1) {
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (const auto& a : args) {
    argv.push_back(const_cast<char*>(a.c_str()));
  }
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    if (stdout_fd >= 0 && dup2(stdout_fd, STDOUT_FILENO) < 0) {
      _exit(126);
    }
    sched_param normal{};
    (void)sched_setscheduler(0, SCHED_OTHER, &normal);  // helpers never inherit the loop's FIFO
    execv(argv[0], argv.data());
    std::fprintf(stderr, "hil: exec %s failed: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  if (pid < 0) {
    std::fprintf(stderr, "hil: fork failed: %s\n", std::strerror(errno));
  }
  return pid;
}

void stop_child(pid_t pid, int sig) {
  if (pid > 0) {
    if (kill(pid, sig) != 0 && errno != ESRCH) {
      std::fprintf(stderr, "hil: kill(%d) failed: %s\n", pid, std::strerror(errno));
    }
    int status = 0;
    (void)waitpid(pid, &status, 0);
  }
}

/// CPU time [s] (user + system) and context switches (voluntary + involuntary) of a process so far,
/// from /proc (diagnostics: how much of the guest's one CPU each side of the bus uses per cycle).
struct ProcessUsage {
  double cpu_s{0.0};
  long switches{0};
};
ProcessUsage process_usage(pid_t pid) {
  ProcessUsage u;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream stat(dir + "/stat");
  std::string line;
  if (std::getline(stat, line)) {
    const auto close = line.rfind(')');  // the command name may contain spaces
    std::istringstream rest(close == std::string::npos ? "" : line.substr(close + 2));
    std::string field;
    double ticks = 0.0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14 || i == 15) {  // utime, stime [clock ticks]
        ticks += std::stod(field);
      }
    }
    u.cpu_s = ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  std::ifstream status(dir + "/status");
  while (std::getline(status, line)) {
    if (line.find("ctxt_switches:") != std::string::npos) {
      u.switches += std::stol(line.substr(line.find(':') + 1));
    }
  }
  return u;
}

/// The drives' first-order lag (drivesim --lag-ms, passed explicitly) [s].
constexpr double kPlantLagS = 0.002;

/// Parses canbusload lines "  vcan0@1000000   1046   54592  ...  5%" into per-interface bit counts
/// per report (one report per second).
void parse_canbusload(const std::string& text, const std::string& iface, std::vector<double>& out) {
  std::size_t pos = 0;
  const std::string key = iface + "@";
  while ((pos = text.find(key, pos)) != std::string::npos) {
    const auto eol = text.find('\n', pos);
    const std::string line =
        text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    unsigned long bitrate = 0;
    unsigned long frames = 0;
    unsigned long bits = 0;
    if (std::sscanf(line.c_str() + key.size(), "%lu %lu %lu", &bitrate, &frames, &bits) == 3 &&
        bitrate > 0) {
      out.push_back(static_cast<double>(bits));
    }
    pos += key.size();
  }
}

/// The master's clock: CLOCK_MONOTONIC, but read once per cycle. Inside UML every syscall costs
/// ~42 µs (no vDSO, clock_gettime included), so the cycle takes one reading after the wake-up and
/// DriveSystem's read_feedback/write_commands see that instant (the cycle's time stamp, as in a
/// real-time loop). Sleeping unfreezes it, so every wait outside the cycle (configure, enable,
/// shutdown) sees live time.
class CycleClock final : public teleop::hal::Clock {
 public:
  [[nodiscard]] TimeNs now_ns() const noexcept override {
    return frozen_ ? cycle_ns_ : real_.now_ns();
  }
  void sleep_until_ns(TimeNs deadline_ns) noexcept override {
    frozen_ = false;
    real_.sleep_until_ns(deadline_ns);
  }
  /// Reads the clock once and holds that reading until the next sleep.
  TimeNs start_cycle() noexcept {
    cycle_ns_ = real_.now_ns();
    frozen_ = true;
    return cycle_ns_;
  }
  /// A live reading even inside a cycle.
  [[nodiscard]] TimeNs real_now_ns() const noexcept { return real_.now_ns(); }

 private:
  teleop::hal::MonotonicClock real_;
  TimeNs cycle_ns_{0};
  bool frozen_{false};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CANopen HIL test driver (master side)"};
  std::string scenario = "track";
  std::string drivesim;
  std::string if0 = "vcan0";
  std::string if1 = "vcan1";
  double duration_s = 5.0;
  int rt_priority = 80;
  int sim_priority = 70;
  std::string sim_log;
  int period_us = 1000;
  app.add_option("--scenario", scenario, "track | heartbeat | emcy | following");
  app.add_option("--drivesim", drivesim, "path of the drivesim executable")->required();
  app.add_option("--if0", if0, "first interface");
  app.add_option("--if1", if1, "second interface");
  app.add_option("--duration", duration_s, "CSP run time of the track scenario [s]");
  app.add_option("--rt-priority", rt_priority, "SCHED_FIFO priority of the master loop");
  app.add_option("--sim-priority", sim_priority, "SCHED_FIFO priority of drivesim (below)");
  app.add_option("--period-us", period_us,
                 "control period [µs]: loop, SYNC and interpolation period of the drives")
      ->check(CLI::Range(100, 100000));
  app.add_option("--sim-log", sim_log, "write drivesim's frame log (--log) to this file");
  bool no_busload = false;
  app.add_flag("--no-canbusload", no_busload,
               "track scenario without the canbusload comparison (canbusload reads frame by "
               "frame: inside UML it cannot keep up with 1 kHz traffic)");
  bool fd = false;
  app.add_flag("--fd", fd,
               "CAN FD mode on the first bus: one shared FD RPDO with every target (the second "
               "bus stays classical)");
  CLI11_PARSE(app, argc, argv);

  co::DriveSystemConfig cfg = co::default_drive_system_config();
  cfg.buses[0].interface = if0;
  cfg.buses[1].interface = if1;
  cfg.cycle_period_s = static_cast<double>(period_us) * 1e-6;  // SYNC, 0x1006, 0x60C2
  cfg.buses[0].fd = fd;
  // One CPU shared with the emulator inside UML, where every syscall costs ~42 us: drivesim is
  // descheduled for up to a few tens of ms at times (seen: 43 ms). Tolerate 50 ms of late TPDOs
  // (at least 3 cycles) before "missed feedback" becomes a fault.
  cfg.tpdo_miss_limit = std::max(3, static_cast<int>(std::ceil(0.050 / cfg.cycle_period_s - 1e-9)));
  int failures = 0;
  auto check = [&failures](bool ok, const std::string& what) {
    std::fprintf(stderr, "hil: %s: %s\n", ok ? "PASS" : "FAIL", what.c_str());
    failures += ok ? 0 : 1;
  };

  pid_t sim = -1;
  pid_t load = -1;
  try {
    teleop::hal::SocketCanConfig c0{};
    c0.interface = if0;
    c0.fd = fd ? teleop::hal::CanFdMode::kRequired : teleop::hal::CanFdMode::kOff;
    teleop::hal::SocketCanConfig c1{};
    c1.interface = if1;
    teleop::hal::SocketCanChannel ch0(c0);
    teleop::hal::SocketCanChannel ch1(c1);
    // --counts-per-unit: the drives' encoder, so drivesim's velocity limit (--max-velocity, in
    // rad/s) is in these joints' units.
    std::vector<std::string> sim_args{drivesim,
                                      "--bus",
                                      if0 + ":1,2,3",
                                      "--bus",
                                      if1 + ":4,5,6",
                                      "--rt-priority",
                                      std::to_string(sim_priority),
                                      "--period-us",
                                      std::to_string(period_us),
                                      "--lag-ms",
                                      std::to_string(kPlantLagS * 1e3),
                                      "--counts-per-unit",
                                      std::to_string(cfg.drives.at(0).counts_per_unit)};
    if (scenario == "emcy") {
      sim_args.insert(sim_args.end(), {"--fault", "5:fault=0x2310@usr1"});
    } else if (scenario == "following") {
      sim_args.insert(sim_args.end(), {"--fault", "2:following@usr1"});
    }
    int log_fd = -1;
    if (!sim_log.empty()) {
      log_fd = open(sim_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log_fd < 0) {
        throw std::runtime_error("cannot open " + sim_log + ": " + std::strerror(errno));
      }
      sim_args.emplace_back("--log");
    }
    sim = spawn(sim_args, log_fd);
    if (log_fd >= 0) {
      (void)close(log_fd);
    }
    if (sim < 0) {
      return 2;
    }
    CycleClock clock;
    clock.sleep_until_ns(clock.now_ns() + 300'000'000);  // let drivesim open its sockets
    co::DriveSystem system(cfg, co::ChannelMap{{"bus0", &ch0}, {"bus1", &ch1}}, clock);
    system.set_service_fault_sink(
        [](co::ServicePhase phase, const co::DriveFault&, const std::string& text) {
          std::fprintf(stderr, "hil: fault during %s: %s\n", co::service_phase_name(phase),
                       text.c_str());
        });
    const TimeNs t_cfg = clock.now_ns();
    system.configure();
    system.enable();
    std::fprintf(stderr, "hil: configured and enabled 6 drives in %.1f ms\n",
                 static_cast<double>(clock.now_ns() - t_cfg) * 1e-6);
    // Configuration runs at normal priority (SDO waits poll); only the cycle is real-time.
    if (rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority;
      if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        std::fprintf(stderr, "hil: SCHED_FIFO %d refused (%s): expect late cycles\n", rt_priority,
                     std::strerror(errno));
      }
    }

    int load_pipe[2] = {-1, -1};
    const bool with_busload = scenario == "track" && !no_busload;
    if (with_busload) {
      if (pipe(load_pipe) != 0) {
        throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
      }
      // Line-buffered through stdbuf: canbusload writes to a pipe, and it is ended with SIGINT.
      // At normal priority: at SCHED_FIFO 60 (below drivesim and this loop) its start-up stopped
      // drivesim's TPDOs for 13 cycles in 5 of 5 runs.
      load = spawn({"/usr/bin/stdbuf", "-oL", "/usr/bin/canbusload", "-i", if0 + "@1000000",
                    if1 + "@1000000"},
                   load_pipe[1]);
      (void)close(load_pipe[1]);
      if (fcntl(load_pipe[0], F_SETFL, O_NONBLOCK) != 0) {
        throw std::runtime_error("fcntl O_NONBLOCK failed");
      }
    }

    const TimeNs period = static_cast<TimeNs>(period_us) * 1000;
    const double period_s = cfg.cycle_period_s;
    // Cycle counts from times, so a longer period covers the same seconds.
    const auto cycles_for = [period_s](double seconds) {
      return static_cast<int>(std::lround(seconds / period_s));
    };
    const int joints = system.joints();
    std::vector<double> start(system.commanded_positions().begin(),
                              system.commanded_positions().end());
    std::vector<double> target = start;
    // Per cycle: lateness, measured positions, targets, fresh/stale feedback (the judgement).
    std::vector<teleop::hil::TrackCycle> run;
    const double run_s = scenario == "track" ? duration_s : 3.0;
    const int cycles = cycles_for(run_s);
    const int settle_cycles = cycles_for(0.5);  // tracking checked after the first 0.5 s
    const int lag_from_cycle = cycles_for(0.6);
    const int load_read_every = std::max(1, cycles_for(0.1));  // drain canbusload's pipe at 10 Hz
    const ProcessUsage master_before = process_usage(getpid());
    const ProcessUsage sim_before = process_usage(sim);
    const TimeNs loop_start = clock.now_ns();
    TimeNs next = loop_start + period;
    TimeNs max_late = 0;
    int overruns = 0;
    std::vector<double> joint_worst(static_cast<std::size_t>(joints), 0.0);
    std::vector<int> fresh(static_cast<std::size_t>(joints), 0);
    std::vector<int> stale_run(static_cast<std::size_t>(joints), 0);
    std::vector<int> longest_stale(static_cast<std::size_t>(joints), 0);
    int trigger_cycle = scenario == "track" ? -1 : cycles_for(1.0);
    TimeNs t_kill = 0;
    std::vector<TimeNs> hb_detect(static_cast<std::size_t>(joints), 0);
    std::vector<TimeNs> hb_last(static_cast<std::size_t>(joints), 0);
    std::vector<TimeNs> hb_late(static_cast<std::size_t>(joints), 0);
    bool emcy_ok = false;
    bool drive_fault_ok = false;
    bool following_ok = false;
    int other_faults = 0;
    std::string load_text;
    for (int k = 0; k < cycles; ++k) {
      clock.sleep_until_ns(next);
      const TimeNs now = clock.start_cycle();  // the cycle's only clock reading
      const TimeNs late = now - next;
      max_late = std::max(max_late, late);
      next += period;
      if (late > period) {
        // Overrun: skip the lost cycles instead of running them back to back (that would starve
        // the emulator, which runs below this loop's priority on the same CPU).
        ++overruns;
        next = now + period;
      }
      const co::CycleFeedback& fb = system.read_feedback();
      for (int i = 0; i < fb.faults.count; ++i) {
        const co::DriveFault& f = fb.faults.items[static_cast<std::size_t>(i)];
        // Only what follows the trigger counts (a starved guest can lose frames before it).
        const bool after = trigger_cycle >= 0 && k > trigger_cycle;
        if (f.kind == co::FaultKind::kHeartbeatTimeout && f.drive >= 0 && after &&
            hb_detect[static_cast<std::size_t>(f.drive)] == 0) {
          hb_detect[static_cast<std::size_t>(f.drive)] = f.time_ns;
          hb_last[static_cast<std::size_t>(f.drive)] =
              fb.drives[static_cast<std::size_t>(f.drive)].last_heartbeat_ns;
          hb_late[static_cast<std::size_t>(f.drive)] = late;
        } else if (after && f.kind == co::FaultKind::kEmcy && f.node == 5 && f.code == 0x2310) {
          emcy_ok = true;
        } else if (after && f.kind == co::FaultKind::kDriveFault && f.node == 5) {
          drive_fault_ok = true;
        } else if (after && f.kind == co::FaultKind::kFollowingError && f.node == 2) {
          following_ok = true;
        } else if (!after) {
          ++other_faults;
          std::fprintf(stderr, "hil: cycle %d: %s\n", k, system.describe(f).c_str());
        }
      }
      // Sine per joint around the start position.
      const double t = static_cast<double>(k) * period_s;
      for (int j = 0; j < joints; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const double amp = 0.2 + 0.02 * j;
        const double w = 2.0 * std::numbers::pi * (0.5 + 0.1 * j);
        // Tracking is judged on fresh feedback (a TPDO received this cycle). A stale position is
        // older by the cycles the drive's answer was late (the emulator descheduled in the
        // one-CPU guest): that is transport delay, counted by the freshness check below.
        const bool is_fresh = fb.drives[jj].feedback_fresh;
        const double error = std::abs(fb.positions[jj] - target[jj]);
        if (k > settle_cycles && trigger_cycle < 0 && is_fresh) {
          joint_worst[jj] = std::max(joint_worst[jj], error);
        }
        fresh[jj] += is_fresh ? 1 : 0;
        stale_run[jj] = is_fresh ? 0 : stale_run[jj] + 1;
        longest_stale[jj] = std::max(longest_stale[jj], stale_run[jj]);
        target[jj] = start[jj] + amp * std::sin(w * t);
      }
      teleop::hil::TrackCycle& row = run.emplace_back();
      row.late_ns = late;
      for (int j = 0; j < joints && j < teleop::hil::kTrackJoints; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        row.measured.at(jj) = fb.positions[jj];
        row.target.at(jj) = target[jj];
        row.fresh.at(jj) = fb.drives[jj].feedback_fresh;
      }
      system.write_commands(target);
      if (k == trigger_cycle) {
        if (scenario == "heartbeat") {
          t_kill = clock.real_now_ns();
          stop_child(sim, SIGKILL);
          sim = -1;
        } else if (kill(sim, SIGUSR1) != 0) {
          throw std::runtime_error(std::string("kill SIGUSR1: ") + std::strerror(errno));
        }
      }
      if (load_pipe[0] >= 0 && k % load_read_every == 0) {
        char buf[512];
        ssize_t n = 0;
        while ((n = read(load_pipe[0], buf, sizeof buf)) > 0) {
          load_text.append(buf, static_cast<std::size_t>(n));
        }
      }
    }
    // Cycles actually run per second: an overrun skips cycles, and with them their frames.
    const double effective_period_s =
        static_cast<double>(clock.now_ns() - loop_start) * 1e-9 / static_cast<double>(cycles);
    std::fprintf(stderr, "hil: %d cycles, worst wake-up lateness %.3f ms, %d overruns\n", cycles,
                 static_cast<double>(max_late) * 1e-6, overruns);
    if (sim > 0) {
      const ProcessUsage master_after = process_usage(getpid());
      const ProcessUsage sim_after = process_usage(sim);
      const double per_cycle_us = 1e6 / static_cast<double>(cycles);
      std::fprintf(stderr,
                   "hil: guest CPU per cycle: master %.0f us, drivesim %.0f us; context switches "
                   "per cycle: master %.2f, drivesim %.2f\n",
                   (master_after.cpu_s - master_before.cpu_s) * per_cycle_us,
                   (sim_after.cpu_s - sim_before.cpu_s) * per_cycle_us,
                   static_cast<double>(master_after.switches - master_before.switches) /
                       static_cast<double>(cycles),
                   static_cast<double>(sim_after.switches - sim_before.switches) /
                       static_cast<double>(cycles));
    }
    // One CPU in UML (docs/reference.md#linux-and-uml-for-hil-tests); a guest starved by its host
    // cannot hold the period, and then no protocol check below means anything. Say so instead of
    // reporting protocol failures.
    check(overruns <= cycles / 20, "the master loop held its " + std::to_string(period_us) +
                                       " us period (" + std::to_string(overruns) + " overruns in " +
                                       std::to_string(cycles) +
                                       " cycles; more than 5 % means the UML guest is starved by "
                                       "an overloaded host: rerun on a quieter machine)");
    for (int j = 0; j < joints; ++j) {
      std::fprintf(stderr,
                   "hil: joint %d: worst |measured - target| %.5f rad (fresh feedback), fresh "
                   "feedback in %d of %d cycles, longest run of stale feedback %d cycles\n",
                   j, joint_worst[static_cast<std::size_t>(j)], fresh[static_cast<std::size_t>(j)],
                   cycles, longest_stale[static_cast<std::size_t>(j)]);
    }
    if (scenario == "track") {
      // The judgement (hil_track_judge.hpp): cycles within 15 cycles after an overrun of the loop
      // are disturbed by the guest's stall, counted and left out like stale feedback.
      teleop::hil::TrackLimits limits;
      limits.joints = joints;
      limits.judge_from_cycle = lag_from_cycle;
      limits.max_lag = 15;
      limits.late_ns = period;
      limits.quiet_window = 15;
      const teleop::hil::TrackVerdict verdict = teleop::hil::judge_track(run, limits);
      const double worst_error = verdict.worst_error;
      const int best_lag = verdict.best_lag;
      const double worst_lagged = verdict.residual;
      std::fprintf(stderr,
                   "hil: worst |measured - target| %.5f rad on fresh feedback (%.5f rad on stale "
                   "feedback, %.5f rad in the %d cycles after overruns, not judged); best lag %d "
                   "cycles leaves %.5f rad\n",
                   worst_error, verdict.worst_stale_error, verdict.worst_disturbed_error,
                   verdict.disturbed_cycles, best_lag, worst_lagged);
      // Judged on fresh, undisturbed feedback only (stale cycles are bounded by the freshness
      // check below, disturbed ones by the overrun check above and the judged share below).
      // Plant: 1 cycle transport + 1 cycle sampling + 1 cycle loop + the 2 ms lag (5 ms at 1 kHz)
      // at up to 0.3 × 2π × 1.0 ≈ 1.9 rad/s (joint 5). Error bound: twice that lag × 1.9 rad/s
      // (19 mrad at 1 kHz) for UML jitter. Lag: 2 .. 3 + ceil(2 ms / P) + 3 cycles (2..8 at 1 kHz).
      // Residual at the best integer lag: 3 mrad + 3 cycles × 1.9 rad/s, the scheduling jitter of
      // the single-CPU UML guest (a measurement up to 3 cycles late; 8.7 mrad at 1 kHz).
      const double v_max = 0.3 * 2.0 * std::numbers::pi * 1.0;
      const double plant_lag_s = 3.0 * period_s + kPlantLagS;
      const double error_bound = 2.0 * plant_lag_s * v_max;
      const int lag_max = 3 + static_cast<int>(std::ceil(kPlantLagS / period_s - 1e-9)) + 3;
      const double residual_bound = 0.003 + 3.0 * period_s * v_max;
      char what[200];
      std::snprintf(what, sizeof what,
                    "measured positions track the targets within the plant's lag (%.5f < %.5f rad)",
                    worst_error, error_bound);
      check(worst_error < error_bound, what);
      std::snprintf(what, sizeof what, "the lag is the plant's (%d in 2..%d cycles)", best_lag,
                    lag_max);
      check(best_lag >= 2 && best_lag <= lag_max, what);
      std::snprintf(what, sizeof what, "after removing the lag the residual is below %.2f mrad",
                    residual_bound * 1e3);
      check(worst_lagged < residual_bound, what);
      // Fresh feedback in at least half of the cycles on every joint: the drives really answer
      // the SYNCs (a starved drivesim gave fresh feedback in 2-182 of 5000 cycles). In the
      // one-CPU guest at 1 kHz a drive's TPDO misses its cycle in 8-21 % of the cycles (seen:
      // 3927-4626 of 5000), so tracking is judged on those fresh cycles only.
      const int min_fresh = *std::min_element(fresh.begin(), fresh.end());
      std::snprintf(
          what, sizeof what,
          "fresh feedback in at least 50 %% of the cycles on every joint (least %d of %d)",
          min_fresh, cycles);
      check(2 * min_fresh >= cycles, what);
      const int min_judged =
          *std::min_element(verdict.judged.begin(), verdict.judged.begin() + std::min(joints, 6));
      std::snprintf(what, sizeof what,
                    "tracking judged in at least 50 %% of the cycles on every joint (fresh and not "
                    "after an overrun; least %d of %d)",
                    min_judged, cycles - lag_from_cycle);
      check(2 * min_judged >= cycles - lag_from_cycle, what);
      check(other_faults == 0, "no fault during " + std::to_string(run_s) + " s of CSP");
      if (!with_busload) {
        std::fprintf(stderr, "hil: bus load not measured in this run (--no-canbusload)\n");
      } else {
        stop_child(load, SIGINT);
        load = -1;
        char buf[512];
        ssize_t n = 0;
        while ((n = read(load_pipe[0], buf, sizeof buf)) > 0) {
          load_text.append(buf, static_cast<std::size_t>(n));
        }
        (void)close(load_pipe[0]);
        const co::BudgetReport budget = co::compute_bus_budget(cfg);
        for (int b = 0; b < 2; ++b) {
          // canbusload's load column is whole percent (coarse at a long period's ~10 %); compare
          // the bit count it reports per 1 s interval with the budget's bits per cycle / period.
          std::vector<double> bits;
          parse_canbusload(load_text, b == 0 ? if0 : if1, bits);
          // Skip the first and last report (partial seconds) and average the rest.
          double sum = 0.0;
          int count = 0;
          for (std::size_t i = 1; i + 1 < bits.size(); ++i) {
            sum += bits[i];
            ++count;
          }
          const double measured_bps = count > 0 ? sum / count : 0.0;
          const co::BusBudget& bb = budget.buses[static_cast<std::size_t>(b)];
          // The budget's bits per cycle at the cycle rate actually run (overruns skip cycles).
          double computed_bps =
              (bb.cyclic_bits_nominal + bb.background_bits_nominal) / effective_period_s;
          const co::BusConfig& bus_cfg = cfg.buses[static_cast<std::size_t>(b)];
          double fd_rpdo_bps = 0.0;
          if (bus_cfg.fd) {
            // canbusload (can-utils 2023.03) opens a classical socket: it never sees the shared
            // CAN FD RPDO, so that frame's bit times (nominal-rate equivalent) are left out here.
            const teleop::hal::CanBitrates rates{bus_cfg.bitrate_bps, bus_cfg.fd_data_bitrate_bps};
            const double fd_bits = static_cast<double>(teleop::hal::can_frame_time_ns(
                                       co::can_fd_length(bb.drives * bb.rpdo_bytes), true, true,
                                       false, teleop::hal::CanStuffing::kNominal, rates)) *
                                   1e-9 * static_cast<double>(bus_cfg.bitrate_bps);
            fd_rpdo_bps = fd_bits / effective_period_s;
            computed_bps -= fd_rpdo_bps;
          }
          char line[320];
          std::snprintf(line, sizeof line,
                        "bus %d: canbusload -i %.0f bit/s = %.2f %% (mean of %d reports), budget "
                        "nominal %.0f bit/s = %.2f %% at %d us (%.1f us per cycle run)%s",
                        b, measured_bps, measured_bps / 1e6 * 100.0, count, computed_bps,
                        bb.nominal_load * 100.0, period_us, effective_period_s * 1e6,
                        bus_cfg.fd ? ", without the FD RPDO canbusload cannot see" : "");
          check(count > 0 && std::abs(measured_bps - computed_bps) <= 0.10 * computed_bps, line);
        }
      }
    } else if (scenario == "heartbeat") {
      check(other_faults == 0, "no fault before the kill");
      const TimeNs timeout = static_cast<TimeNs>(cfg.heartbeat_timeout_ms) * 1'000'000;
      for (int j = 0; j < joints; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const TimeNs since = hb_detect[jj] - hb_last[jj];
        char line[200];
        std::snprintf(line, sizeof line,
                      "joint %d: heartbeat loss reported %.3f ms after the last heartbeat "
                      "(timeout %lld ms + 1 cycle + %.3f ms lateness), %.1f ms after the kill",
                      j, static_cast<double>(since) * 1e-6,
                      static_cast<long long>(timeout / 1'000'000),
                      static_cast<double>(hb_late[jj]) * 1e-6,
                      static_cast<double>(hb_detect[jj] - t_kill) * 1e-6);
        check(hb_detect[jj] != 0 && since > timeout && since <= timeout + period + hb_late[jj],
              line);
      }
    } else if (scenario == "emcy") {
      check(other_faults == 0, "no fault before SIGUSR1");
      check(emcy_ok, "EMCY 0x2310 from node 5 reached the master as kEmcy");
      check(drive_fault_ok, "node 5's fault state reached the master as kDriveFault");
    } else if (scenario == "following") {
      check(other_faults == 0, "no fault before SIGUSR1");
      check(following_ok, "node 2's stalled motor reached the master as kFollowingError");
    } else {
      check(false, "unknown scenario " + scenario);
    }
    if (sim > 0) {
      stop_child(sim, SIGTERM);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil: error: %s\n", e.what());
    stop_child(sim, SIGKILL);
    stop_child(load, SIGKILL);
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
