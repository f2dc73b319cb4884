// DriveSystem against emulated drives on the in-memory bus (SimClock, one thread): configuration
// over SDO, enabling, CSP tracking, the services, and the allocation-free cycle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "alloc_counter.hpp"
#include "drive_rig.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace co = teleop::hal::canopen;
using co::Cia402State;
using teleop::test::DriveRig;

TEST(DriveSystem, ConfigureRemapsPdosAndSetsTimingObjects) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.system->configure();
  for (int node = 1; node <= 6; ++node) {
    auto* d = rig.drives.drive(static_cast<co::NodeId>(node));
    ASSERT_NE(d, nullptr);
    auto& od = d->od();
    EXPECT_EQ(d->nmt_state(), co::NmtState::kOperational);
    EXPECT_EQ(od.get(co::od::kRpdoMap, 0), 1U);
    EXPECT_EQ(od.get(co::od::kRpdoMap, 1), 0x607A0020U);
    EXPECT_EQ(od.get(co::od::kRpdoComm, 1), 0x200U + node);
    EXPECT_EQ(od.get(co::od::kRpdoComm, 2), 1U);
    EXPECT_EQ(od.get(co::od::kRpdoMap + 1, 0), 1U);
    EXPECT_EQ(od.get(co::od::kRpdoMap + 1, 1), 0x60400010U);
    EXPECT_EQ(od.get(co::od::kRpdoComm + 1, 2), 255U);
    EXPECT_EQ(od.get(co::od::kTpdoMap, 0), 1U);
    EXPECT_EQ(od.get(co::od::kTpdoMap, 1), 0x60640020U);
    EXPECT_EQ(od.get(co::od::kTpdoComm, 2), 1U);
    EXPECT_EQ(od.get(co::od::kTpdoMap + 1, 1), 0x60410010U);
    EXPECT_EQ(od.get(co::od::kTpdoComm + 1, 5), 100U);
    EXPECT_NE(od.get(co::od::kTpdoComm + 2, 1) & co::pdo_comm::kCobIdInvalid, 0U);
    EXPECT_EQ(od.get(co::od::kProducerHeartbeat, 0), 100U);
    EXPECT_EQ(od.get(co::od::kConsumerHeartbeat, 1), (0x7FU << 16) | 150U);
    EXPECT_EQ(od.get(co::od::kCommunicationCyclePeriod, 0), 1000U);
    EXPECT_EQ(od.get(co::od::kInterpolationPeriod, 1), 1U);
    EXPECT_EQ(static_cast<std::int8_t>(od.get(co::od::kInterpolationPeriod, 2)), -3);
    EXPECT_EQ(static_cast<std::int8_t>(od.get(co::od::kModesDisplay, 0)), co::kModeCsp);
    // 0.05 rad × 2^17 × 100 / 2π counts.
    EXPECT_EQ(
        od.get(co::od::kFollowingErrorWindow, 0),
        static_cast<std::uint32_t>(std::lround(0.05 * 131072.0 * 100.0 / (2 * std::numbers::pi))));
  }
}

TEST(DriveSystem, EnableTargetsEqualActualSoNothingJumps) {
  teleop::hal::sim::MotorParams motor{};
  motor.initial_position = 123456;  // drives start away from zero
  DriveRig rig(teleop::test::six_drive_config(), motor);
  rig.bring_up();
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(rig.system->commanded_positions()[static_cast<std::size_t>(j)],
                rig.system->counts_to_joint(j, 123456), 1e-12);
  }
  // Hold the commanded positions for 50 cycles: no drive moves by a single count.
  std::array<double, 6> hold{};
  for (std::size_t j = 0; j < 6; ++j) {
    hold[j] = rig.system->commanded_positions()[j];
  }
  for (int k = 0; k < 50; ++k) {
    const auto& fb = rig.next_cycle();
    ASSERT_TRUE(fb.faults.empty()) << rig.system->describe(fb.faults.items[0]);
    EXPECT_TRUE(fb.all_operation_enabled);
    rig.system->write_commands(hold);
  }
  for (int node = 1; node <= 6; ++node) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(node))->position(), 123456);
  }
}

TEST(DriveSystem, CspTracksASinePerJointWithinThePlantLag) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  const double dt = 0.001;
  std::array<double, 6> target{};
  double worst_error = 0.0;
  double worst_lag_model_error = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const auto& fb = rig.next_cycle();
    ASSERT_TRUE(fb.faults.empty()) << k << ": " << rig.system->describe(fb.faults.items[0]);
    const double t = k * dt;
    for (std::size_t j = 0; j < 6; ++j) {
      const double amp = 0.2 + 0.05 * static_cast<double>(j);
      const double w = 2 * std::numbers::pi * 0.5;
      if (k > 200) {
        // Feedback lags the target by the loop (1 cycle), the transport delay (1 cycle) and the
        // lag (2 ms): compare with the target 4 cycles back, allowing the velocity × error bound.
        const double past = amp * std::sin(w * (t - 0.004));
        worst_lag_model_error = std::max(worst_lag_model_error, std::abs(fb.positions[j] - past));
        worst_error = std::max(worst_error, std::abs(fb.positions[j] - target[j]));
      }
      target[j] = amp * std::sin(w * t);
    }
    rig.system->write_commands(target);
  }
  std::printf("tracking: worst |measured - target| %.5f rad, vs target 4 ms earlier %.5f rad\n",
              worst_error, worst_lag_model_error);
  // Peak velocity 0.45 × π rad/s ≈ 1.41 rad/s: 4 ms of lag ≈ 5.7 mrad between target and feedback.
  EXPECT_LT(worst_error, 0.0075);
  EXPECT_GT(worst_error, 0.001);  // a lag must exist: the plant is not bypassed
  EXPECT_LT(worst_lag_model_error, 0.002);
}

TEST(DriveSystem, SignOffsetAndCountsMapJointToDrive) {
  auto cfg = teleop::test::six_drive_config();
  cfg.drives[2].sign = -1;
  cfg.drives[2].offset = 0.5;
  DriveRig rig(cfg);
  rig.bring_up();
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j];
  }
  target[2] = 0.6;  // 0.1 rad from the offset, negative direction in counts
  for (int k = 0; k < 300; ++k) {
    (void)rig.next_cycle();
    rig.system->write_commands(target);
  }
  const double cpr = 131072.0 * 100.0 / (2 * std::numbers::pi);
  // The emulated drive 3 starts at count 0 = joint 0.5 rad.
  EXPECT_EQ(rig.drives.drive(3)->target(), static_cast<std::int32_t>(std::lround(-0.1 * cpr)));
  EXPECT_NEAR(rig.next_cycle().positions[2], 0.6, 1.0 / cpr);
}

TEST(DriveSystem, DisableQuickStopAndFaultResetServices) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.system->disable();
  for (int n = 1; n <= 6; ++n) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(n))->state(), Cia402State::kReadyToSwitchOn);
  }
  rig.system->enable();
  rig.system->quick_stop();
  for (int n = 1; n <= 6; ++n) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(n))->state(), Cia402State::kQuickStopActive);
  }
  rig.system->enable();  // from quick stop: disable voltage, then the normal sequence
  rig.drives.drive(4)->inject_fault(0x2310);
  rig.clock.advance_ns(1'000'000);
  rig.system->fault_reset();
  EXPECT_EQ(rig.drives.drive(4)->state(), Cia402State::kSwitchOnDisabled);
  rig.system->enable();
  EXPECT_EQ(rig.drives.drive(4)->state(), Cia402State::kOperationEnabled);
}

TEST(DriveSystem, DisableAfterQuickStopDeEnergisesEveryDrive) {
  // The daemon's shutdown order: quick stop, then disable. From quick stop active "shutdown" is no
  // CiA 402 transition; the drives must still end de-energised (switch on disabled).
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.system->quick_stop();
  rig.system->disable();
  for (int n = 1; n <= 6; ++n) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(n))->state(),
              Cia402State::kSwitchOnDisabled);
  }
}

TEST(DriveSystem, EnableRecoversADriveThatStartsInFault) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.system->configure();
  rig.drives.drive(2)->inject_fault(0x4210);
  rig.clock.advance_ns(1'000'000);
  rig.system->enable();  // fault → reset edge → switch on disabled → ... → operation enabled
  EXPECT_EQ(rig.drives.drive(2)->state(), Cia402State::kOperationEnabled);
}

TEST(DriveSystem, EnableTimesOutWithTheDriveNamed) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.system->configure();
  rig.drives.drive(5)->set_mute(true);
  try {
    rig.system->enable();
    FAIL() << "enable succeeded with a silent drive";
  } catch (const co::CanopenError& e) {
    EXPECT_NE(std::string(e.what()).find("node 5"), std::string::npos) << e.what();
  }
}

TEST(DriveSystem, BootTimeoutNamesTheMissingDrive) {
  auto cfg = teleop::test::six_drive_config();
  cfg.boot_timeout_ms = 100;
  DriveRig rig(cfg);
  rig.drives.drive(6)->set_mute(true);
  try {
    rig.system->configure();
    FAIL();
  } catch (const co::DriveStateError& e) {
    EXPECT_EQ(e.node(), 6);
    EXPECT_NE(std::string(e.what()).find("no boot-up message from drive 'j6'"), std::string::npos)
        << e.what();
  }
}

// The drives' power-on boot-ups are still queued at the master when configure() resets them;
// drive 6 then stays silent. Those stale boot-ups must not pass for answers to the reset:
// configure() has to time out on drive 6, not go on to configure a drive that never rebooted.
// `junk` frames of a node that is not configured are queued ahead of the boot-ups, so that some
// stale boot-ups are still queued after configure() drained the bus once before the reset (a
// drain takes at most 512 frames per bus) and only their receive stamps give them away.
void expect_boot_timeout_despite_stale_boot_ups(int junk) {
  auto cfg = teleop::test::six_drive_config();
  cfg.boot_timeout_ms = 100;
  DriveRig rig(cfg);
  std::size_t bus = 0;  // the bus drive 6 is on
  for (std::size_t b = 0; b < cfg.buses.size(); ++b) {
    if (cfg.buses[b].name == cfg.drives[5].bus) {
      bus = b;
    }
  }
  ASSERT_EQ(cfg.drives[5].node_id, 6);
  teleop::hal::CanFrame other{};
  other.id = co::cob::kHeartbeat + 99;  // node 99: on the bus, not one of ours
  other.len = 1;
  other.data[0] = 0x05;
  for (int n = 0; n < junk; ++n) {
    ASSERT_EQ(rig.tap_endpoints[bus]->send(other), teleop::hal::SendStatus::kOk);
  }
  // One 10 ms step: the emulator runs once, at its end, so the boot-ups are stamped with the very
  // instant configure() then sends the reset: the closest a stale boot-up can come to an answer.
  rig.clock.advance_ns(10'000'000);
  const auto before = rig.tap(bus);
  EXPECT_EQ(std::count_if(before.begin(), before.end(),
                          [](const teleop::hal::CanFrame& f) {
                            return f.id == co::cob::kHeartbeat + 6 && f.len == 1 && f.data[0] == 0;
                          }),
            1);
  rig.drives.drive(6)->set_mute(true);  // drive 6 does not answer the reset
  const teleop::hal::TimeNs reset_at = rig.clock.now_ns();
  try {
    rig.system->configure();
    FAIL() << "configure() took a stale boot-up for the answer to the reset";
  } catch (const co::DriveStateError& e) {
    EXPECT_EQ(e.node(), 6);
    EXPECT_NE(std::string(e.what()).find("no boot-up message from drive 'j6'"), std::string::npos)
        << e.what();
  } catch (const std::exception& e) {
    FAIL() << "expected the boot timeout, got: " << e.what();
  }
  // It waited the whole boot timeout for drive 6.
  EXPECT_GE(rig.clock.now_ns() - reset_at, 100'000'000);
}

TEST(DriveSystem, StaleBootUpIsNotTakenForTheAnswerToTheReset) {
  expect_boot_timeout_despite_stale_boot_ups(0);
}

TEST(DriveSystem, StaleBootUpBehindABacklogIsRecognisedByItsStamp) {
  expect_boot_timeout_despite_stale_boot_ups(900);
}

TEST(DriveSystem, ConfigureAfterStaleBootUpsWaitsForTheRealOnes) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.clock.advance_ns(10'000'000);  // power-on boot-ups queued, unread
  const teleop::hal::TimeNs reset_at = rig.clock.now_ns();
  rig.system->configure();
  // The answers come one boot delay (2 ms) after the reset, so configure() took at least that.
  EXPECT_GE(rig.clock.now_ns() - reset_at, 2'000'000);
  for (int node = 1; node <= 6; ++node) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(node))->nmt_state(),
              co::NmtState::kOperational)
        << "node " << node;
  }
}

TEST(DriveSystem, CycleIsAllocationFree) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  std::array<double, 6> target{};
  std::uint64_t allocations = 0;
  for (int k = 0; k < 500; ++k) {
    rig.next_cycle_ns += 1'000'000;
    rig.clock.sleep_until_ns(rig.next_cycle_ns);  // the emulator (which may allocate) runs here
    teleop::test::AllocationScope scope;
    const auto& fb = rig.system->read_feedback();
    for (std::size_t j = 0; j < 6; ++j) {
      target[j] = 0.1 * std::sin(0.01 * k + static_cast<double>(j)) + fb.positions[j] * 0.0;
    }
    rig.system->write_commands(target);
    if (k == 250) {
      rig.system->request_quick_stop();
    }
    allocations += scope.allocations();
  }
  EXPECT_EQ(allocations, 0U);
}
