// Every fault of the cycle API reaches the master as the right typed fault within one cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "drive_rig.hpp"

namespace co = teleop::hal::canopen;
using co::FaultKind;
using teleop::test::DriveRig;

namespace {
/// Runs cycles holding the commanded positions until `kind` shows up (or `max_cycles`); returns
/// the cycle index it appeared in (-1 = never) and stores the fault.
int run_until(DriveRig& rig, FaultKind kind, int max_cycles, co::DriveFault* out = nullptr,
              const std::function<void(int, std::array<double, 6>&)>& shape = {}) {
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j];
  }
  for (int k = 0; k < max_cycles; ++k) {
    const auto& fb = rig.next_cycle();
    for (int i = 0; i < fb.faults.count; ++i) {
      if (fb.faults.items[static_cast<std::size_t>(i)].kind == kind) {
        if (out != nullptr) {
          *out = fb.faults.items[static_cast<std::size_t>(i)];
        }
        return k;
      }
    }
    if (shape) {
      shape(k, target);
    }
    rig.system->write_commands(target);
  }
  return -1;
}
}  // namespace

TEST(DriveFaults, HeartbeatLossDetectedWithinTimeoutPlusOneCycle) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  (void)run_until(rig, FaultKind::kEmcy, 300);  // run a while: heartbeats flow
  rig.drives.drive(5)->set_mute(true);
  co::DriveFault fault{};
  const int k = run_until(rig, FaultKind::kHeartbeatTimeout, 1000, &fault);
  ASSERT_GE(k, 0);
  EXPECT_EQ(fault.node, 5);
  EXPECT_EQ(fault.drive, 4);
  const auto& status = rig.system->read_feedback().drives[4];
  EXPECT_FALSE(status.heartbeat_ok);
  const teleop::hal::TimeNs since_last = fault.time_ns - status.last_heartbeat_ns;
  EXPECT_GT(since_last, 250'000'000);              // not before the consumer timeout
  EXPECT_LE(since_last, 250'000'000 + 1'000'000);  // and within one cycle after it
  EXPECT_NE(rig.system->describe(fault).find("heartbeat timeout"), std::string::npos);
}

TEST(DriveFaults, MutedDriveAlsoMissesTpdos) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  (void)run_until(rig, FaultKind::kEmcy, 10);
  rig.drives.drive(2)->set_mute(true);
  co::DriveFault fault{};
  const int k = run_until(rig, FaultKind::kMissedTpdo, 10, &fault);
  EXPECT_EQ(k, rig.config.tpdo_miss_limit - 1);  // the cycle the limit is reached
  EXPECT_EQ(fault.node, 2);
}

TEST(DriveFaults, DroppedTpdoEveryThirdIsToleratedBelowTheLimit) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.drives.drive(1)->set_drop_every_nth_tpdo(3);
  EXPECT_EQ(run_until(rig, FaultKind::kMissedTpdo, 100), -1);  // single losses, limit 2
  rig.drives.drive(1)->set_drop_every_nth_tpdo(1);             // all lost
  EXPECT_GE(run_until(rig, FaultKind::kMissedTpdo, 5), 0);
}

TEST(DriveFaults, InjectedEmcyIsDecodedAndTheDriveFaults) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  (void)run_until(rig, FaultKind::kEmcy, 5);
  rig.drives.drive(4)->inject_fault(0x2310);
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    target[j] = rig.system->commanded_positions()[j];
  }
  rig.system->write_commands(target);
  const auto& fb = rig.next_cycle();  // the very next cycle carries every consequence
  bool emcy = false;
  for (int i = 0; i < fb.faults.count; ++i) {
    const auto& f = fb.faults.items[static_cast<std::size_t>(i)];
    if (f.kind == FaultKind::kEmcy) {
      emcy = true;
      EXPECT_EQ(f.code, 0x2310);
      EXPECT_EQ(f.node, 4);
      EXPECT_STREQ(f.name, "continuous over-current");
      EXPECT_EQ(f.error_register & 0x01, 0x01);
      EXPECT_NE(rig.system->describe(f).find("0x2310 'continuous over-current'"), std::string::npos)
          << rig.system->describe(f);
    }
  }
  EXPECT_TRUE(emcy);
  EXPECT_TRUE(fb.faults.contains(FaultKind::kDriveFault));
  EXPECT_TRUE(fb.faults.contains(FaultKind::kLeftOperationEnabled));
  EXPECT_EQ(fb.drives[3].state, co::Cia402State::kFault);
  EXPECT_FALSE(fb.all_operation_enabled);
}

TEST(DriveFaults, FollowingErrorFromAStalledMotor) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.drives.drive(3)->set_stalled(true);
  co::DriveFault fault{};
  // Ramp joint 2 at 1 rad/s: the window is 0.05 rad, the timeout 10 ms -> about 60 ms.
  const int k = run_until(rig, FaultKind::kFollowingError, 500, &fault,
                          [](int, std::array<double, 6>& t) { t[2] += 0.001; });
  ASSERT_GE(k, 0);
  EXPECT_EQ(fault.node, 3);
  EXPECT_NEAR(k, 60, 6);
  EXPECT_NE(fault.code & co::statusword::kFollowingError, 0);
}

TEST(DriveFaults, MasterSilentMakesDrivesQuickStopWithEmcy8130) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  // Monitoring starts with the first master heartbeat each drive receives (CiA 301): cycle first.
  (void)run_until(rig, FaultKind::kEmcy, 100);
  // The master stops its cycle (no heartbeat, no SYNC) for 200 ms > 150 ms consumer time.
  rig.clock.advance_ns(200'000'000);
  const auto& fb = rig.system->read_feedback();
  int emcy_8130 = 0;
  for (int i = 0; i < fb.faults.count; ++i) {
    const auto& f = fb.faults.items[static_cast<std::size_t>(i)];
    emcy_8130 += (f.kind == FaultKind::kEmcy && f.code == 0x8130) ? 1 : 0;
  }
  EXPECT_EQ(emcy_8130, 6);
  EXPECT_TRUE(fb.faults.contains(FaultKind::kLeftOperationEnabled));
  for (int n = 1; n <= 6; ++n) {
    EXPECT_EQ(rig.drives.drive(static_cast<co::NodeId>(n))->state(),
              co::Cia402State::kQuickStopActive);
  }
}

TEST(DriveFaults, BusOffAndErrorPassiveAreReported) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.master_endpoints[1]->force_bus_state(teleop::hal::BusState::kErrorPassive);
  co::DriveFault fault{};
  EXPECT_EQ(run_until(rig, FaultKind::kErrorPassive, 3, &fault), 0);
  EXPECT_EQ(fault.bus, 1);
  rig.master_endpoints[0]->force_bus_state(teleop::hal::BusState::kBusOff);
  EXPECT_EQ(run_until(rig, FaultKind::kBusOff, 3, &fault), 0);
  EXPECT_EQ(fault.bus, 0);
  EXPECT_EQ(fault.drive, -1);
}

TEST(DriveFaults, WrongTpdoLengthIsAPdoLengthFault) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  rig.drives.drive(6)->set_tpdo_wrong_length(true);
  co::DriveFault fault{};
  EXPECT_EQ(run_until(rig, FaultKind::kPdoLength, 5, &fault), 1);
  EXPECT_EQ(fault.code, 5);  // 5 bytes instead of 4
}

TEST(DriveFaults, WrongRpdoLengthMakesTheDriveSendEmcy8210Or8220) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  teleop::hal::CanFrame f{};
  f.id = 0x201;
  f.len = 2;  // RPDO1 is mapped to 4 bytes
  ASSERT_EQ(rig.master_endpoints[0]->send(f), teleop::hal::SendStatus::kOk);
  co::DriveFault fault{};
  ASSERT_EQ(run_until(rig, FaultKind::kEmcy, 3, &fault), 0);
  EXPECT_EQ(fault.code, 0x8210);
  f.len = 6;
  f.id = 0x202;
  ASSERT_EQ(rig.master_endpoints[0]->send(f), teleop::hal::SendStatus::kOk);
  ASSERT_EQ(run_until(rig, FaultKind::kEmcy, 3, &fault), 0);
  EXPECT_EQ(fault.code, 0x8220);
  EXPECT_STREQ(fault.name, "PDO length exceeded");
}

TEST(DriveFaults, NonFiniteAndOutOfLimitTargetsAreCheckedBeforeSending) {
  DriveRig rig(teleop::test::six_drive_config());
  rig.bring_up();
  std::array<double, 6> target{};
  (void)rig.next_cycle();
  target[0] = std::nan("");
  target[1] = 10.0;  // limit 3 rad
  EXPECT_EQ(rig.system->write_commands(target), 2);
  EXPECT_TRUE(rig.system->last_write_faults().contains(FaultKind::kInvalidCommand));
  EXPECT_TRUE(rig.system->last_write_faults().contains(FaultKind::kCommandLimited));
  EXPECT_DOUBLE_EQ(rig.system->commanded_positions()[1], 3.0);
  const auto& fb = rig.next_cycle();
  EXPECT_TRUE(fb.faults.contains(FaultKind::kInvalidCommand));
  EXPECT_EQ(rig.drives.drive(2)->target(), rig.system->joint_to_counts(1, 3.0));
  EXPECT_EQ(rig.drives.drive(1)->target(), 0);  // previous target kept
}

namespace {
/// Wraps a channel and can refuse sends like a full SocketCAN queue (ENOBUFS).
class FullQueueChannel final : public teleop::hal::CanChannel {
 public:
  explicit FullQueueChannel(teleop::hal::CanChannel& inner) : inner_(inner) {}
  bool full{false};
  teleop::hal::SendStatus send(const teleop::hal::CanFrame& f) noexcept override {
    return full ? teleop::hal::SendStatus::kTxQueueFull : inner_.send(f);
  }
  bool receive(teleop::hal::CanFrame& f) noexcept override { return inner_.receive(f); }
  bool wait_readable(std::chrono::nanoseconds t) noexcept override {
    return inner_.wait_readable(t);
  }
  [[nodiscard]] teleop::hal::BusState bus_state() const noexcept override {
    return inner_.bus_state();
  }
  std::uint32_t take_errors() noexcept override { return inner_.take_errors(); }
  [[nodiscard]] teleop::hal::CanCounters counters() const noexcept override {
    return inner_.counters();
  }
  [[nodiscard]] bool fd_enabled() const noexcept override { return false; }
  [[nodiscard]] std::string_view name() const noexcept override { return "full-queue"; }

 private:
  teleop::hal::CanChannel& inner_;
};
}  // namespace

TEST(DriveFaults, FullTxQueueIsReportedInTheSameAndNextCycle) {
  teleop::hal::SimClock clock{1'000'000'000};
  auto cfg = teleop::test::six_drive_config();
  cfg.buses.resize(1);
  cfg.drives.resize(3);
  teleop::hal::InMemoryBus bus(clock);
  auto& master = bus.add_endpoint(teleop::test::endpoint_config("m"));
  auto& sim = bus.add_endpoint(teleop::test::endpoint_config("d"));
  FullQueueChannel wrapped(master);
  teleop::hal::sim::EmulatedDriveSet drives;
  drives.add_bus_from_config(sim, cfg, "bus0");
  (void)drives.attach(clock);
  co::DriveSystem system(cfg, co::ChannelMap{{"bus0", &wrapped}}, clock);
  system.configure();
  system.enable();
  wrapped.full = true;
  std::array<double, 3> target{};
  EXPECT_EQ(system.write_commands(target), 4);  // 3 RPDOs + SYNC refused
  EXPECT_TRUE(system.last_write_faults().contains(FaultKind::kTxQueueFull));
  clock.advance_ns(1'000'000);
  const auto& fb = system.read_feedback();
  EXPECT_TRUE(fb.faults.contains(FaultKind::kTxQueueFull));
  drives.stop();
}
