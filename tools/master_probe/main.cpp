// teleop-master-probe: opens a master backend from command-line settings, prints samples and rate
// statistics. Exit codes: 0 ok, 1 bad arguments, 2 open/start failed, 3 device error while running.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "probe_stats.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/master_factory.hpp"
#include "teleop/hal/master/replay_master.hpp"

namespace teleop::tools {
namespace {

const char* status_name(hal::MasterStatus s) {
  return hal::master_status_name(s).data();  // a literal: NUL-terminated
}

struct Options {
  std::string backend{"mock"};
  std::string scenario{"hold"};
  std::string record;
  double duration_s{5.0};
  double poll_hz{1000.0};
  double print_hz{10.0};
  std::vector<double> tremor_hz;
  double tremor_um{100.0};
};

int run(const hal::MasterConfig& config, const Options& opt) {
  hal::MonotonicClock clock;
  std::unique_ptr<hal::MasterDevice> dev;
  try {
    dev = hal::make_master_device(config, clock);
    dev->open();
    std::printf("device: %s  serial: %s  max force %.2f N  workspace %.0f x %.0f x %.0f mm\n",
                dev->info().model.c_str(), dev->info().serial.c_str(), dev->info().max_force_n,
                dev->info().workspace_m.x() * 1e3, dev->info().workspace_m.y() * 1e3,
                dev->info().workspace_m.z() * 1e3);
    dev->start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "teleop-master-probe: %s\n", e.what());
    return 2;
  }
  std::vector<hal::ReplayRow> recorded;
  ProbeStats stats;
  const auto poll_ns = static_cast<hal::TimeNs>(1e9 / opt.poll_hz);
  const auto print_every = static_cast<std::uint64_t>(opt.poll_hz / opt.print_hz);
  const hal::TimeNs start = clock.now_ns();
  const hal::TimeNs end = start + static_cast<hal::TimeNs>(opt.duration_s * 1e9);
  std::uint64_t last_seq = 0;
  hal::TimeNs first_ts = -1;
  bool said_calibration = false;
  bool said_force_fault = false;
  int rc = 0;
  for (hal::TimeNs next = start; next < end; next += poll_ns) {
    clock.sleep_until_ns(next);
    dev->poll(clock.now_ns());  // as the loop does: a replay's time 0 is the first poll
    const hal::MasterSample s = dev->latest(clock.now_ns());
    stats.add(s);
    if (!opt.record.empty() && s.sequence != last_seq &&
        s.status != hal::MasterStatus::kNotStarted) {
      if (first_ts < 0) {
        first_ts = s.timestamp_ns;
      }
      recorded.push_back(
          hal::ReplayRow{s.timestamp_ns - first_ts, s.position(), s.orientation(), s.buttons, 0});
    }
    last_seq = s.sequence;
    if (print_every > 0 && stats.polls() % print_every == 1) {
      std::printf("t %8.3f s  seq %8llu  pos [%8.3f %8.3f %8.3f] mm  buttons %u  %s\n",
                  static_cast<double>(s.timestamp_ns - start) * 1e-9,
                  static_cast<unsigned long long>(s.sequence), s.position_m[0] * 1e3,
                  s.position_m[1] * 1e3, s.position_m[2] * 1e3, s.buttons, status_name(s.status));
    }
    if (s.status == hal::MasterStatus::kNotCalibrated && !said_calibration) {
      std::printf("not calibrated: %s\n", s.error.text);  // once; the status column repeats it
      said_calibration = true;
    } else if (s.status == hal::MasterStatus::kOk && said_calibration) {
      std::printf("calibrated\n");
      said_calibration = false;
    }
    if (s.force_fault && !said_force_fault) {
      std::printf("force fault (force output off until re-enabled): %s\n", s.error.text);
      said_force_fault = true;
    }
    if (s.status == hal::MasterStatus::kError) {
      std::fprintf(stderr, "teleop-master-probe: device error: %s\n", s.error.text);
      rc = 3;
      break;
    }
  }
  dev->stop();
  dev->close();
  std::printf(
      "samples %llu  mean rate %.1f Hz  jitter %.1f us  missed by poller %llu  stale polls %llu "
      "of %llu  error polls %llu\n",
      static_cast<unsigned long long>(stats.samples()), stats.mean_rate_hz(),
      stats.jitter_s() * 1e6, static_cast<unsigned long long>(stats.missed()),
      static_cast<unsigned long long>(stats.stale_polls()),
      static_cast<unsigned long long>(stats.polls()),
      static_cast<unsigned long long>(stats.error_polls()));
  if (rc == 0 && stats.samples() == 0) {
    std::fprintf(stderr,
                 "teleop-master-probe: the device opened but produced no sample in %.1f s (servo "
                 "scheduler not running, or the device was lost after setup)\n",
                 opt.duration_s);
    rc = 3;
  }
  if (!opt.record.empty()) {
    std::ofstream out(opt.record);
    hal::write_replay_csv(out, recorded);
    if (!out) {
      std::fprintf(stderr, "teleop-master-probe: cannot write '%s'\n", opt.record.c_str());
      return rc != 0 ? rc : 2;
    }
    std::printf("recorded %zu samples to %s\n", recorded.size(), opt.record.c_str());
  }
  return rc;
}

}  // namespace
}  // namespace teleop::tools

int main(int argc, char** argv) {
  using teleop::hal::MasterConfig;
  teleop::tools::Options opt;
  MasterConfig config;
  double amplitude_mm = config.mock.amplitude_m * 1e3;
  double radius_mm = config.mock.radius_m * 1e3;
  double height_mm = config.mock.height_amplitude_m * 1e3;
  double noise_um = 0.0;
  CLI::App app{"teleop-master-probe: open a master device, print samples and rate statistics"};
  app.add_option("--backend", opt.backend, "mock | replay | openhaptics")
      ->check(CLI::IsMember({"mock", "replay", "openhaptics"}));
  app.add_option("--duration", opt.duration_s, "how long to probe [s]")->check(CLI::PositiveNumber);
  app.add_option("--poll-hz", opt.poll_hz, "reader poll rate [Hz]")->check(CLI::PositiveNumber);
  app.add_option("--print-hz", opt.print_hz, "sample lines printed per second (0: none)");
  app.add_option("--rate", config.rate_hz, "mock/replay production rate [Hz]");
  app.add_option("--stale-age-ms", config.stale_age_ms, "stale age [ms]");
  app.add_option("--scenario", opt.scenario,
                 "mock: hold | line_x | circle | conical_pendulum | figure_eight");
  app.add_option("--amplitude-mm", amplitude_mm, "mock: line / figure-eight amplitude [mm]");
  app.add_option("--radius-mm", radius_mm, "mock: circle / pendulum radius [mm]");
  app.add_option("--frequency-hz", config.mock.frequency_hz, "mock: motion frequency [Hz]");
  app.add_option("--height-mm", height_mm, "mock: pendulum height oscillation [mm]");
  app.add_option("--tremor-hz", opt.tremor_hz, "mock: tremor sinusoid frequencies [Hz]");
  app.add_option("--tremor-um", opt.tremor_um, "mock: amplitude of each tremor sinusoid [um]");
  app.add_option("--noise-um", noise_um, "mock: white noise RMS [um]");
  app.add_option("--replay-file", config.replay.path, "replay: CSV recording");
  app.add_flag("--loop", config.replay.loop, "replay: loop the recording");
  app.add_option("--device", config.openhaptics.device_name, "openhaptics: device name");
  app.add_flag("--force", config.openhaptics.force_enabled, "openhaptics: enable force output");
  app.add_option("--record", opt.record, "write the samples seen to this CSV (replay format)");
  CLI11_PARSE(app, argc, argv);

  config.backend = *teleop::hal::parse_master_backend(opt.backend);
  const auto scenario = teleop::hal::parse_mock_scenario(opt.scenario);
  if (!scenario) {
    std::fprintf(stderr,
                 "--scenario '%s': allowed hold, line_x, circle, conical_pendulum, "
                 "figure_eight\n",
                 opt.scenario.c_str());
    return 1;
  }
  config.mock.scenario = *scenario;
  config.mock.drive = teleop::hal::ProducerDrive::kThread;
  config.replay.drive = teleop::hal::ProducerDrive::kThread;
  config.mock.amplitude_m = amplitude_mm * 1e-3;
  config.mock.radius_m = radius_mm * 1e-3;
  config.mock.height_amplitude_m = height_mm * 1e-3;
  for (const double f : opt.tremor_hz) {
    config.mock.tremor.components.push_back({f, opt.tremor_um, 0.0, {1.0, 0.0, 0.0}});
  }
  config.mock.tremor.noise_rms_um = noise_um;
  return teleop::tools::run(config, opt);
}
