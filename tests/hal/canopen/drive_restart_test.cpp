// A second DriveSystem on drives that a first one stopped slowly (the emulated drives take their
// power_down_delay_ns to leave operation enabled and quick stop active, like drivesim
// --slow-stop-ms): a daemon restart on the same set of drives, as on a cart; and what configure()
// says when the drives' boot-ups are stamped before its reset (the receive-stamp error that made a
// second teleopd on the same drivesim fail in the systemd HIL test).
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "drive_rig.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace co = teleop::hal::canopen;
namespace hal = teleop::hal;
namespace drivesim = teleop::hal::sim;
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

namespace {
/// A master channel whose receive stamps are `shift_ns` early: the SocketCAN stamp error (an
/// interrupted realtime-monotonic offset measurement) that failed the systemd HIL restart.
class EarlyStampChannel final : public hal::CanChannel {
 public:
  EarlyStampChannel(hal::CanChannel& inner, TimeNs shift_ns) : inner_(inner), shift_ns_(shift_ns) {}
  hal::SendStatus send(const hal::CanFrame& frame) noexcept override { return inner_.send(frame); }
  bool receive(hal::CanFrame& frame) noexcept override {
    if (!inner_.receive(frame)) {
      return false;
    }
    frame.timestamp_ns -= shift_ns_;
    return true;
  }
  bool wait_readable(std::chrono::nanoseconds timeout) noexcept override {
    return inner_.wait_readable(timeout);
  }
  [[nodiscard]] hal::BusState bus_state() const noexcept override { return inner_.bus_state(); }
  std::uint32_t take_errors() noexcept override { return inner_.take_errors(); }
  [[nodiscard]] hal::CanCounters counters() const noexcept override { return inner_.counters(); }
  [[nodiscard]] bool fd_enabled() const noexcept override { return inner_.fd_enabled(); }
  [[nodiscard]] std::string_view name() const noexcept override { return inner_.name(); }

 private:
  hal::CanChannel& inner_;
  TimeNs shift_ns_;
};
}  // namespace

TEST(DriveRestart, BootUpsStampedBeforeTheResetFailConfigureWithTheStampsNamed) {
  // Boot-ups come 2 ms after the reset (the emulated boot delay) but are stamped 15 ms early, as
  // in the HIL run: none counts, and the time-out says why instead of blaming the wiring.
  RestartRig rig(0);
  rig.config.boot_timeout_ms = 200;
  std::vector<std::unique_ptr<EarlyStampChannel>> channels;
  co::ChannelMap map;
  for (std::size_t b = 0; b < rig.buses.size(); ++b) {
    auto& ep = rig.buses[b]->add_endpoint(
        teleop::test::endpoint_config(rig.config.buses[b].interface + "-master"));
    channels.push_back(std::make_unique<EarlyStampChannel>(ep, 15 * kMs));
    map[rig.config.buses[b].name] = channels.back().get();
  }
  co::DriveSystem system(rig.config, map, rig.clock);
  std::string what;
  try {
    system.configure();
  } catch (const co::DriveStateError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("no boot-up message from drive 'j1'"), std::string::npos) << what;
  EXPECT_NE(what.find("its receive stamp is 1"), std::string::npos) << what;  // 13-15 ms
  EXPECT_NE(what.find("ms before the reset; are the receive stamps right?"), std::string::npos)
      << what;
}
