// The emulated CAN backend: make_emulated_bus() opens an EmulatedBus whose drives answer the master
// with nobody stepping them, on a SimClock (its advance hook) and on the real clock (the channel
// itself, no thread).
#include "teleop/hal/sim/emulated_bus.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "alloc_counter.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/can_backend.hpp"

namespace teleop {
namespace {

namespace co = hal::canopen;

constexpr std::array<double, 6> kHome{0.1, -0.2, 0.3, -0.4, 0.5, -0.6};  // [rad]

/// The two buses of the default drive system, emulated, with the drives standing at kHome.
struct EmulatedRig {
  co::DriveSystemConfig config = co::default_drive_system_config();
  std::vector<std::unique_ptr<hal::sim::EmulatedBus>> opened;
  std::unique_ptr<co::DriveSystem> system;

  /// `lenient`: supervision timeouts of seconds, for the real-clock tests: a loaded machine may
  /// deschedule this process for longer than the default timeouts (150 ms master heartbeat, 100 ms
  /// SDO). What those tests check is that the bus follows without a thread; the supervision has
  /// SimClock tests of its own.
  explicit EmulatedRig(hal::Clock& clock, bool lenient = false) {
    if (lenient) {
      config.drive_master_timeout_ms = 5000;
      config.heartbeat_timeout_ms = 5000;
      config.sdo_timeout_ms = 5000;
      config.enable_timeout_ms = 5000;
    }
    co::ChannelMap map;
    for (auto& b : config.buses) {
      b.interface = "mem-" + b.name;
      opened.push_back(hal::sim::make_emulated_bus(
          b, hal::sim::emulated_drives(config, b.name, {}, kHome), clock));
      map[b.name] = opened.back().get();
    }
    system = std::make_unique<co::DriveSystem>(config, map, clock);
  }
};

TEST(EmulatedDrives, StandAtTheirHomePositionInCounts) {
  const co::DriveSystemConfig config = co::default_drive_system_config();
  control::ServoPlantParams servo;
  servo.delay_cycles = 2;
  servo.lag_time_constant_s = 0.004;
  servo.max_velocity_rad_s = 3.0;
  servo.counts_per_unit = 1.0;  // replaced by each drive's
  const auto drives = hal::sim::emulated_drives(config, "bus1", servo, kHome);
  ASSERT_EQ(drives.size(), 3U);                         // nodes 4-6, joints 3-5
  const double cpr = config.drives[3].counts_per_unit;  // 2^17 * 100 / 2 pi = 2086075.67 per rad
  EXPECT_NEAR(cpr, 2086075.67, 0.01);
  EXPECT_EQ(drives[0].node, 4);
  EXPECT_EQ(drives[0].motor.initial_position, static_cast<std::int32_t>(std::round(-0.4 * cpr)));
  EXPECT_EQ(drives[2].motor.initial_position, static_cast<std::int32_t>(std::round(-0.6 * cpr)));
  EXPECT_DOUBLE_EQ(drives[1].motor.servo.max_velocity_rad_s, 3.0);
  EXPECT_DOUBLE_EQ(drives[1].motor.servo.counts_per_unit, cpr);
  EXPECT_EQ(drives[1].motor.servo.delay_cycles, 2);
  EXPECT_DOUBLE_EQ(drives[1].motor.servo.lag_time_constant_s, 0.004);
}

TEST(EmulatedBus, DrivesArePoweredOnAlreadyBootedWithoutABootUp) {
  hal::SimClock clock(1'000'000'000);
  hal::sim::EmulatedBusConfig config;
  config.bitrates.nominal_bps = 1'000'000;
  config.drives.resize(2);
  config.drives[0].node = 1;
  config.drives[1].node = 2;
  hal::sim::EmulatedBus bus(config, clock);
  EXPECT_TRUE(bus.clock_hosted());
  EXPECT_EQ(bus.drive(1)->nmt_state(), co::NmtState::kPreOperational);
  EXPECT_EQ(bus.drive(2)->state(), co::Cia402State::kSwitchOnDisabled);
  // Silent until the master talks (0x1017 is 0 until configured): no boot-up from the power-on.
  hal::CanFrame f{};
  for (int step = 0; step < 10; ++step) {
    clock.advance_ns(10'000'000);
    EXPECT_FALSE(bus.receive(f)) << "frame 0x" << std::hex << f.id;
  }
  // NMT reset communication to all: one boot-up from each drive, after its boot delay (2 ms).
  hal::CanFrame reset{};
  reset.id = co::cob::kNmt;
  reset.len = 2;
  reset.data[0] = static_cast<std::uint8_t>(co::NmtCommand::kResetCommunication);
  reset.data[1] = 0;
  ASSERT_EQ(bus.send(reset), hal::SendStatus::kOk);
  std::vector<std::uint32_t> boot_ups;
  for (int step = 0; step < 10; ++step) {
    clock.advance_ns(1'000'000);
    while (bus.receive(f)) {
      EXPECT_EQ(f.data[0], static_cast<std::uint8_t>(co::NmtState::kBootUp));
      boot_ups.push_back(f.id);
    }
  }
  EXPECT_EQ(boot_ups,
            (std::vector<std::uint32_t>{co::cob::kHeartbeat + 1, co::cob::kHeartbeat + 2}));
}

/// Enables every drive, ramps the joints by `step` [rad] per cycle for `cycles` 1 ms cycles, and
/// returns the largest |measured - home - ramp| at the end [rad].
double ramp(EmulatedRig& rig, hal::Clock& clock, int cycles, double step) {
  rig.system->configure();
  rig.system->enable();
  std::array<double, 6> target = kHome;
  hal::TimeNs next = clock.now_ns();
  // A cycle that is late (on the real clock: this process was descheduled) starts a new grid
  // instead of catching up with back-to-back cycles, in which the motors would get no time: with
  // the catch-up, a 200 ms stall injected mid-ramp left the joints 5.3 mrad short at the end (the
  // hold's 30 cycles ran within a millisecond), as a loaded machine once did to this test.
  auto next_cycle = [&] {
    next = std::max(next + 1'000'000, clock.now_ns());
    clock.sleep_until_ns(next);
  };
  for (int c = 0; c < cycles; ++c) {
    next_cycle();
    (void)rig.system->read_feedback();
    for (double& t : target) {
      t += step;
    }
    (void)rig.system->write_commands(target);
  }
  for (int c = 0; c < 30; ++c) {  // hold: the motors settle (delay, lag)
    next_cycle();
    (void)rig.system->read_feedback();
    (void)rig.system->write_commands(target);
  }
  const co::CycleFeedback& fb = rig.system->read_feedback();
  double worst = 0.0;
  for (std::size_t j = 0; j < 6; ++j) {
    worst = std::max(worst, std::abs(fb.positions[j] - target[j]));
  }
  return worst;
}

TEST(EmulatedBus, FollowsOnASimClockFromItsHook) {
  hal::SimClock clock(1'000'000'000);
  EmulatedRig rig(clock);
  EXPECT_TRUE(rig.opened[0]->clock_hosted());
  EXPECT_LT(ramp(rig, clock, 200, 1e-4), 1e-5);  // 20 mrad ramped, within one count-ish
  EXPECT_EQ(rig.opened[1]->drive(5)->state(), co::Cia402State::kOperationEnabled);
}

TEST(EmulatedBus, TheChannelHostsTheDrivesWhenTheClockTakesNoHook) {
  // A SimClock with every slot used behaves like a real clock towards the bus.
  hal::SimClock clock(1'000'000'000);
  int dummy = 0;
  for (int i = 0; i < hal::SimClock::kMaxHooks; ++i) {
    ASSERT_TRUE(clock.add_advance_hook([](void*, hal::TimeNs) {}, &dummy));
  }
  EmulatedRig rig(clock);
  EXPECT_FALSE(rig.opened[0]->clock_hosted());
  EXPECT_LT(ramp(rig, clock, 200, 1e-4), 1e-5);
}

TEST(EmulatedBus, FollowsOnTheRealClockWithoutAThread) {
  hal::MonotonicClock clock;
  EmulatedRig rig(clock, true);
  EXPECT_FALSE(rig.opened[0]->clock_hosted());
  EXPECT_LT(ramp(rig, clock, 100, 1e-4), 1e-5);
}

TEST(EmulatedBus, ReceivingPollsTheDrivesWithoutAllocating) {
  hal::MonotonicClock clock;
  EmulatedRig rig(clock, true);
  rig.system->configure();
  rig.system->enable();
  std::array<double, 6> target = kHome;
  hal::TimeNs next = clock.now_ns();
  const std::uint64_t before = test::allocation_count();
  for (int c = 0; c < 200; ++c) {
    next += 1'000'000;
    clock.sleep_until_ns(next);
    (void)rig.system->read_feedback();
    target[0] += 1e-5;
    (void)rig.system->write_commands(target);
  }
  EXPECT_EQ(test::allocation_count() - before, 0U);
  EXPECT_GT(rig.opened[0]->drive(1)->syncs(), 150U);  // the drives took the SYNCs
}

}  // namespace
}  // namespace teleop
