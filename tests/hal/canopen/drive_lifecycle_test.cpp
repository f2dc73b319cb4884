// The blocking drive services (configure, enable, quick stop, disable, fault reset) hand every
// fault they see to the service sink at once, the fault decides the outcome, nothing seen in a
// service reaches the cycle afterwards, the stops are bounded and touch only energised drives, and
// the master heartbeat keeps going through every wait. Faults are injected into the emulated
// drives at each phase; times are simulated (SimClock).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drive_rig.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace co = teleop::hal::canopen;
using co::Cia402Command;
using co::FaultKind;
using co::ServicePhase;
using co::StopOutcome;
using teleop::hal::TimeNs;
using teleop::test::DriveRig;

namespace {
constexpr TimeNs kMs = 1'000'000;

/// One fault as the sink saw it, with the clock time it was handed over.
struct Seen {
  ServicePhase phase;
  co::DriveFault fault;
  std::string text;
  TimeNs at_ns;
};

/// A rig whose service sink records every fault with the time it arrived.
struct LifecycleRig : DriveRig {
  std::vector<Seen> seen;
  explicit LifecycleRig(co::DriveSystemConfig cfg = teleop::test::six_drive_config())
      : DriveRig(std::move(cfg)) {
    system->set_service_fault_sink(
        [this](ServicePhase phase, const co::DriveFault& f, const std::string& text) {
          seen.push_back({phase, f, text, clock.now_ns()});
        });
  }
  /// The first fault of `kind` from `node` the sink received (nullptr = none).
  const Seen* first(FaultKind kind, int node) const {
    for (const Seen& s : seen) {
      if (s.fault.kind == kind && s.fault.node == node) {
        return &s;
      }
    }
    return nullptr;
  }
  /// Runs `n` cycles holding position; returns every fault read_feedback() delivered.
  std::vector<co::DriveFault> cycles(int n) {
    std::vector<co::DriveFault> out;
    next_cycle_ns = clock.now_ns();
    for (int k = 0; k < n; ++k) {
      const auto& fb = next_cycle();
      for (int i = 0; i < fb.faults.count; ++i) {
        out.push_back(fb.faults.items[static_cast<std::size_t>(i)]);
      }
      system->write_commands(system->commanded_positions());
    }
    return out;
  }
};

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const co::CanopenError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

TEST(DriveLifecycle, FaultDuringSdoConfigurationStopsConfigureAtOnce) {
  LifecycleRig rig;
  rig.drives.drive(3)->inject_fault_on_write(co::od::kModesOfOperation, 0x5530);
  const std::string err = error_of([&] { rig.system->configure(); });
  ASSERT_NE(err, "") << "configure() went on after the drive faulted";
  EXPECT_NE(err.find("configuring drive 'j3'"), std::string::npos) << err;
  EXPECT_NE(err.find("(EMCY) 0x5530"), std::string::npos) << err;
  const Seen* s = rig.first(FaultKind::kEmcy, 3);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kConfigure);
  const TimeNs fired = rig.drives.drive(3)->injection_fired_ns();
  EXPECT_LE(s->at_ns - fired, 2 * kMs) << "handed over within one SDO poll of the EMCY";
  // The configuration stopped there: within a few SDO round trips of the fault.
  EXPECT_LE(rig.clock.now_ns() - fired, 10 * kMs);
}

TEST(DriveLifecycle, DriveRefusingNmtStartIsANodeStateFaultNotAnEnableTimeout) {
  LifecycleRig rig;
  rig.drives.drive(4)->set_refuse_nmt_start(true);
  const std::string err = error_of([&] { rig.system->configure(); });
  ASSERT_NE(err, "");
  EXPECT_NE(err.find("NMT start not confirmed"), std::string::npos) << err;
  EXPECT_NE(err.find("node 4"), std::string::npos) << err;
  EXPECT_NE(err.find("heartbeat reports 'pre-operational', expected 'operational'"),
            std::string::npos)
      << err;
  const Seen* s = rig.first(FaultKind::kNodeStateChanged, 4);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kConfigure);
  // The drive took the NMT start (and refused it) within a poll of its sending.
  const TimeNs after_start = s->at_ns - rig.drives.drive(4)->injection_fired_ns();
  EXPECT_GE(after_start, 249 * kMs) << "not before heartbeat_timeout_ms (250 ms)";
  EXPECT_LE(after_start, 251 * kMs) << "within a poll of it";
  // No other drive is blamed.
  for (const Seen& x : rig.seen) {
    EXPECT_EQ(x.fault.node, 4) << x.text;
  }
}

TEST(DriveLifecycle, PreOperationalHeartbeatCrossingTheNmtStartIsNoStateChange) {
  // The drive's pre-operational heartbeat that was on the bus while the master sent NMT start
  // arrives after the start: it must not count as the drive refusing or leaving operational.
  LifecycleRig rig;
  rig.drives.drive(5)->set_crossing_heartbeat_on_start(true);
  rig.bring_up();
  EXPECT_EQ(rig.first(FaultKind::kNodeStateChanged, 5), nullptr);
  for (const co::DriveFault& f : rig.cycles(600)) {
    EXPECT_NE(f.kind, FaultKind::kNodeStateChanged);
  }
  EXPECT_EQ(rig.system->read_feedback().drives[4].nmt, co::NmtState::kOperational);
}

TEST(DriveLifecycle, FaultWhileEnablingFailsEnableAtOnceAndIsNotReplayedLater) {
  LifecycleRig rig;
  rig.system->configure();
  rig.drives.drive(2)->inject_fault_on_command(Cia402Command::kEnableOperation, 0x7500);
  const TimeNs t0 = rig.clock.now_ns();
  const std::string err = error_of([&] { rig.system->enable(); });
  ASSERT_NE(err, "");
  EXPECT_NE(err.find("enabling stopped"), std::string::npos) << err;
  EXPECT_NE(err.find("(EMCY) 0x7500"), std::string::npos) << err;
  const TimeNs fired = rig.drives.drive(2)->injection_fired_ns();
  ASSERT_GE(fired, t0);
  const Seen* s = rig.first(FaultKind::kEmcy, 2);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kEnable);
  EXPECT_LE(s->at_ns - fired, 2 * kMs);
  EXPECT_LE(rig.clock.now_ns() - fired, 2 * kMs) << "enable() gave up at once, no timeout";
  EXPECT_TRUE(rig.system->last_service_faults().contains(FaultKind::kEmcy));
  // The cycle afterwards gets nothing from the enable phase.
  const auto& fb = rig.system->read_feedback();
  EXPECT_EQ(fb.faults.count, 0);
}

TEST(DriveLifecycle, LatchedFaultIsReportedInConfigureResetByEnableAndNotReplayedAfterReady) {
  LifecycleRig rig;
  rig.system->configure();
  rig.drives.drive(6)->inject_fault(0x2310);
  rig.clock.advance_ns(2 * kMs);
  rig.system->configure();  // a drive found in fault at start-up
  ASSERT_NE(rig.first(FaultKind::kDriveFault, 6), nullptr) << "reported while configuring";
  rig.system->enable();  // resets it
  EXPECT_EQ(rig.drives.drive(6)->state(), co::Cia402State::kOperationEnabled);
  for (const co::DriveFault& f : rig.cycles(50)) {
    ADD_FAILURE() << "stale fault delivered after ready: " << rig.system->describe(f);
  }
}

TEST(DriveLifecycle, FaultDuringQuickStopIsReportedAtOnceAndCountedInFault) {
  LifecycleRig rig;
  rig.bring_up();
  (void)rig.cycles(20);
  rig.drives.drive(1)->inject_fault_on_command(Cia402Command::kQuickStop, 0x8130);
  const co::StopReport qs = rig.system->quick_stop();
  EXPECT_EQ(qs.in_fault, 1);
  EXPECT_EQ(qs.done, 5);
  EXPECT_EQ(qs.outcome[0], StopOutcome::kInFault);
  const Seen* s = rig.first(FaultKind::kEmcy, 1);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kQuickStop);
  EXPECT_LE(s->at_ns - rig.drives.drive(1)->injection_fired_ns(), 2 * kMs);
  EXPECT_NE(s->text.find("(EMCY) 0x8130"), std::string::npos) << s->text;
  const co::StopReport off = rig.system->disable();
  EXPECT_EQ(off.done, 5);
  EXPECT_EQ(off.in_fault, 1) << "a drive in fault is not 'disabled'";
  EXPECT_FALSE(off.all_done());
}

TEST(DriveLifecycle, FaultDuringDisableIsReportedAtOnceAndCountedInFault) {
  LifecycleRig rig;
  rig.bring_up();
  (void)rig.cycles(20);
  rig.drives.drive(4)->inject_fault_on_command(Cia402Command::kShutdown, 0x3210);
  const co::StopReport off = rig.system->disable();
  EXPECT_EQ(off.outcome[3], StopOutcome::kInFault);
  EXPECT_EQ(off.in_fault, 1);
  EXPECT_EQ(off.done, 5);
  const Seen* s = rig.first(FaultKind::kEmcy, 4);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kDisable);
  EXPECT_LE(s->at_ns - rig.drives.drive(4)->injection_fired_ns(), 2 * kMs);
}

TEST(DriveLifecycle, FaultWhileRunningThenFaultResetThatRefaultsFailsAtOnce) {
  LifecycleRig rig;
  rig.bring_up();
  (void)rig.cycles(20);
  rig.drives.drive(2)->inject_fault(0x4310);  // running: the cycle reports it
  bool in_cycle = false;
  for (const co::DriveFault& f : rig.cycles(5)) {
    in_cycle = in_cycle || (f.kind == FaultKind::kEmcy && f.code == 0x4310);
  }
  EXPECT_TRUE(in_cycle);
  EXPECT_TRUE(rig.seen.empty()) << "the cycle's faults are not the services'";
  rig.drives.drive(2)->inject_fault_on_command(Cia402Command::kFaultReset, 0x4310);
  const std::string err = error_of([&] { rig.system->fault_reset(); });
  ASSERT_NE(err, "");
  EXPECT_NE(err.find("fault reset stopped"), std::string::npos) << err;
  EXPECT_NE(err.find("(EMCY) 0x4310"), std::string::npos) << err;
  const TimeNs fired = rig.drives.drive(2)->injection_fired_ns();
  EXPECT_LE(rig.clock.now_ns() - fired, 2 * kMs) << "no wait for the reset timeout";
  const Seen* s = rig.first(FaultKind::kEmcy, 2);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->phase, ServicePhase::kFaultReset);
}

TEST(DriveLifecycle, StopWaitIsBoundedAndTheMasterHeartbeatKeepsGoing) {
  // One drive ignores the quick stop: the wait lasts the whole enable_timeout_ms (500 ms), well
  // past the drives' master-heartbeat consumer time (150 ms). The master heartbeat goes on, so no
  // drive quick-stops on its own with EMCY 0x8130, and the stop ends at the timeout.
  LifecycleRig rig;
  rig.bring_up();
  (void)rig.cycles(20);
  (void)rig.tap(0);
  rig.drives.drive(3)->set_ignore_controlword(true);
  // Every clock sleep runs the advance hooks: count the wait's steps.
  int sleeps = 0;
  ASSERT_TRUE(
      rig.clock.add_advance_hook([](void* n, TimeNs) { ++*static_cast<int*>(n); }, &sleeps));
  const TimeNs t0 = rig.clock.now_ns();
  const co::StopReport qs = rig.system->quick_stop();
  const TimeNs took = rig.clock.now_ns() - t0;
  rig.clock.remove_advance_hooks(&sleeps);
  EXPECT_LE(sleeps, 505) << "the wait sleeps 1 ms a step; it does not poll every 250 us";
  EXPECT_EQ(qs.outcome[2], StopOutcome::kNoResponse);
  EXPECT_EQ(qs.done, 5);
  EXPECT_GE(took, 500 * kMs);
  EXPECT_LE(took, 503 * kMs) << "one deadline for all drives";
  EXPECT_FALSE(rig.system->last_service_faults().contains(FaultKind::kEmcy));
  TimeNs last = t0;
  TimeNs max_gap = 0;
  int beats = 0;
  for (const auto& f : rig.tap(0)) {
    if (f.id == co::cob::kHeartbeat + rig.config.master_node_id) {
      max_gap = std::max(max_gap, f.timestamp_ns - last);
      last = f.timestamp_ns;
      ++beats;
    }
  }
  EXPECT_GE(beats, 9);
  EXPECT_LE(max_gap, (rig.config.master_heartbeat_ms + 1) * kMs);
}

TEST(DriveLifecycle, FailedStartUpStopsOnlyDrivesThatStartedAndReturnsAtOnce) {
  auto cfg = teleop::test::six_drive_config();
  cfg.boot_timeout_ms = 20'000;
  LifecycleRig rig(cfg);
  rig.drives.drive(6)->set_mute(true);  // missing drive
  const TimeNs t0 = rig.clock.now_ns();
  EXPECT_NE(error_of([&] { rig.system->configure(); }).find("no boot-up message"),
            std::string::npos);
  EXPECT_LE(rig.clock.now_ns() - t0, 20'002 * kMs);
  const TimeNs t1 = rig.clock.now_ns();
  const co::StopReport qs = rig.system->quick_stop();
  const co::StopReport off = rig.system->disable();
  EXPECT_EQ(qs.not_started, 6);
  EXPECT_EQ(off.not_started, 6);
  EXPECT_LE(rig.clock.now_ns() - t1, 4 * kMs) << "nothing to wait for";
}

TEST(DriveLifecycle, EnableFailureStopsTheEnergisedDrivesOnly) {
  LifecycleRig rig;
  rig.system->configure();
  rig.drives.drive(5)->set_ignore_controlword(true);  // stays 'switch on disabled'
  EXPECT_NE(error_of([&] { rig.system->enable(); }).find("no transition out of"),
            std::string::npos);
  const TimeNs t0 = rig.clock.now_ns();
  const co::StopReport qs = rig.system->quick_stop();
  EXPECT_EQ(qs.outcome[4], StopOutcome::kNotStarted);
  EXPECT_EQ(qs.done, 5);
  const co::StopReport off = rig.system->disable();
  EXPECT_EQ(off.done, 5);
  EXPECT_LE(rig.clock.now_ns() - t0, 10 * kMs);
  for (int n = 1; n <= 6; ++n) {
    if (n != 5) {
      EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(n))->state(),
                co::Cia402State::kSwitchOnDisabled)
          << "node " << n;
    }
  }
}
