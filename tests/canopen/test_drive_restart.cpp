// A second DriveSystem on drives that a first one stopped slowly (the emulated drives take their
// power_down_delay_ns to leave operation enabled and quick stop active, like drivesim
// --slow-stop-ms): a daemon restart on the same set of drives, as on a cart.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "sim_rig.hpp"

namespace co = teleop::hal::canopen;
namespace hal = teleop::hal;
namespace drivesim = teleop::tools::drivesim;
using hal::TimeNs;

namespace {
constexpr TimeNs kMs = 1'000'000;

/// Slow drives on in-memory buses (timeouts as in tests/systemd/teleopd-uml-vcan.yaml);
/// DriveSystems come and go on them, each on fresh endpoints.
struct RestartRig {
  hal::SimClock clock{1'000'000'000};
  co::DriveSystemConfig config = teleop::test::six_drive_config();
  std::vector<std::unique_ptr<hal::InMemoryBus>> buses;
  drivesim::EmulatedDriveSet drives;

  explicit RestartRig(TimeNs power_down_delay_ns) {
    config.master_heartbeat_ms = 100;
    config.drive_master_timeout_ms = 10000;
    config.drive_heartbeat_ms = 100;
    config.heartbeat_timeout_ms = 3000;
    config.enable_timeout_ms = 3000;
    config.boot_timeout_ms = 3000;
    for (std::size_t b = 0; b < config.buses.size(); ++b) {
      config.buses[b].interface = "mem" + std::to_string(b);
      buses.push_back(std::make_unique<hal::InMemoryBus>(clock));
      auto& sim = buses.back()->add_endpoint(
          teleop::test::endpoint_config(config.buses[b].interface + "-drives"));
      std::vector<drivesim::DriveParams> params;
      for (const auto& d : config.drives) {
        if (d.bus == config.buses[b].name) {
          drivesim::DriveParams p{};
          p.node = d.node_id;
          p.power_down_delay_ns = power_down_delay_ns;
          params.push_back(p);
        }
      }
      drives.add_bus(sim, params);
    }
    (void)drives.attach(clock);
  }
  ~RestartRig() { drives.stop(); }

  /// A new master (a new daemon process): new endpoints on the buses, a new DriveSystem.
  std::unique_ptr<co::DriveSystem> new_master(int n) {
    co::ChannelMap map;
    for (std::size_t b = 0; b < buses.size(); ++b) {
      auto& ep = buses[b]->add_endpoint(
          teleop::test::endpoint_config(config.buses[b].interface + "-master" + std::to_string(n)));
      map[config.buses[b].name] = &ep;
    }
    return std::make_unique<co::DriveSystem>(config, map, clock);
  }
  /// Runs `cycles` 1 ms cycles of `s` holding position.
  void run(co::DriveSystem& s, int cycles) {
    TimeNs next = clock.now_ns();
    for (int k = 0; k < cycles; ++k) {
      next += 1 * kMs;
      clock.sleep_until_ns(next);
      (void)s.read_feedback();
      (void)s.write_commands(s.commanded_positions());
    }
  }
};
}  // namespace

/// Milliseconds between the first master's exit and the second one's configure().
class DriveRestart : public ::testing::TestWithParam<int> {};

TEST_P(DriveRestart, SecondMasterConfiguresAndEnablesDrivesAFirstOneStoppedSlowly) {
  RestartRig rig(2000 * kMs);
  {
    auto first = rig.new_master(1);
    first->configure();
    first->enable();
    rig.run(*first, 500);
    const TimeNs t0 = rig.clock.now_ns();
    const co::StopReport quick = first->quick_stop();
    const TimeNs t1 = rig.clock.now_ns();
    const co::StopReport off = first->disable();
    const TimeNs t2 = rig.clock.now_ns();
    EXPECT_TRUE(quick.all_done());
    EXPECT_TRUE(off.all_done());
    EXPECT_GE(t1 - t0, 2000 * kMs) << "the slow power-down is in effect";
    EXPECT_GE(t2 - t1, 2000 * kMs);
  }
  rig.clock.sleep_until_ns(rig.clock.now_ns() + GetParam() * kMs);
  // The same drives, still operational and sending heartbeats: a new master resets and takes them.
  auto second = rig.new_master(2);
  ASSERT_NO_THROW(second->configure());
  ASSERT_NO_THROW(second->enable());
  const co::CycleFeedback& fb = second->read_feedback();
  EXPECT_TRUE(fb.all_operation_enabled);
}

// At once, and after the drives' master heartbeat timeout (10 s) ran out.
INSTANTIATE_TEST_SUITE_P(Gaps, DriveRestart, ::testing::Values(1000, 12000));
