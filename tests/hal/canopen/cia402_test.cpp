// CiA 402 state machine: statusword table (docs/reference.md#cia-402-controlword-and-statusword),
// controlword commands, every transition of the drive side (pure function and the emulated drive),
// fault-reset edge and quick stop.
#include "teleop/hal/canopen/cia402.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace co = teleop::hal::canopen;
using co::Cia402Command;
using co::Cia402State;

TEST(Statusword, DecodesEveryRowOfTheTable) {
  struct Row {
    std::uint16_t sw;
    Cia402State state;
  };
  // Values with unrelated bits set (voltage, warning, remote, target reached) to test the masks.
  const Row rows[] = {
      {0x0000, Cia402State::kNotReadyToSwitchOn},
      {0x0230, Cia402State::kNotReadyToSwitchOn},
      {0x0040, Cia402State::kSwitchOnDisabled},
      {0x0270, Cia402State::kSwitchOnDisabled},
      {0x0021, Cia402State::kReadyToSwitchOn},
      {0x0231, Cia402State::kReadyToSwitchOn},
      {0x0023, Cia402State::kSwitchedOn},
      {0x0633, Cia402State::kSwitchedOn},
      {0x0027, Cia402State::kOperationEnabled},
      {0x1637, Cia402State::kOperationEnabled},
      {0x0007, Cia402State::kQuickStopActive},
      {0x0217, Cia402State::kQuickStopActive},
      {0x000F, Cia402State::kFaultReactionActive},
      {0x023F, Cia402State::kFaultReactionActive},
      {0x0008, Cia402State::kFault},
      {0x2238, Cia402State::kFault},
  };
  for (const Row& r : rows) {
    EXPECT_EQ(co::decode_statusword(r.sw), r.state) << std::hex << r.sw;
  }
  EXPECT_EQ(co::decode_statusword(0x0001), Cia402State::kUnknown);
  for (auto s :
       {Cia402State::kNotReadyToSwitchOn, Cia402State::kSwitchOnDisabled,
        Cia402State::kReadyToSwitchOn, Cia402State::kSwitchedOn, Cia402State::kOperationEnabled,
        Cia402State::kQuickStopActive, Cia402State::kFaultReactionActive, Cia402State::kFault}) {
    EXPECT_EQ(co::decode_statusword(co::statusword::for_state(s)), s);
  }
}

TEST(Controlword, DecodesCommandsAndTheFaultResetEdge) {
  EXPECT_EQ(co::decode_controlword(0x06, 0), Cia402Command::kShutdown);
  EXPECT_EQ(co::decode_controlword(0x07, 0), Cia402Command::kSwitchOn);
  EXPECT_EQ(co::decode_controlword(0x0F, 0), Cia402Command::kEnableOperation);
  EXPECT_EQ(co::decode_controlword(0x00, 0), Cia402Command::kDisableVoltage);
  EXPECT_EQ(co::decode_controlword(0x0D, 0), Cia402Command::kDisableVoltage);  // bit 1 low
  EXPECT_EQ(co::decode_controlword(0x02, 0), Cia402Command::kQuickStop);
  EXPECT_EQ(co::decode_controlword(0x0B, 0), Cia402Command::kQuickStop);  // bit 2 low
  EXPECT_EQ(co::decode_controlword(0x80, 0x00), Cia402Command::kFaultReset);
  EXPECT_EQ(co::decode_controlword(0x80, 0x80), Cia402Command::kNone);  // no edge
  EXPECT_EQ(co::decode_controlword(0x8F, 0x0F), Cia402Command::kFaultReset);
}

TEST(Cia402Transitions, EveryTransitionOfTheDriveSide) {
  struct T {
    Cia402State from;
    Cia402Command cmd;
    Cia402State to;
  };
  using S = Cia402State;
  using C = Cia402Command;
  const T table[] = {
      {S::kSwitchOnDisabled, C::kShutdown, S::kReadyToSwitchOn},         // 2
      {S::kReadyToSwitchOn, C::kSwitchOn, S::kSwitchedOn},               // 3
      {S::kSwitchedOn, C::kEnableOperation, S::kOperationEnabled},       // 4
      {S::kOperationEnabled, C::kSwitchOn, S::kSwitchedOn},              // 5 disable operation
      {S::kSwitchedOn, C::kShutdown, S::kReadyToSwitchOn},               // 6
      {S::kReadyToSwitchOn, C::kDisableVoltage, S::kSwitchOnDisabled},   // 7
      {S::kReadyToSwitchOn, C::kQuickStop, S::kSwitchOnDisabled},        // 7
      {S::kOperationEnabled, C::kShutdown, S::kReadyToSwitchOn},         // 8
      {S::kOperationEnabled, C::kDisableVoltage, S::kSwitchOnDisabled},  // 9
      {S::kSwitchedOn, C::kDisableVoltage, S::kSwitchOnDisabled},        // 10
      {S::kSwitchedOn, C::kQuickStop, S::kSwitchOnDisabled},             // 10
      {S::kOperationEnabled, C::kQuickStop, S::kQuickStopActive},        // 11
      {S::kQuickStopActive, C::kDisableVoltage, S::kSwitchOnDisabled},   // 12
      {S::kFault, C::kFaultReset, S::kSwitchOnDisabled},                 // 15
      {S::kQuickStopActive, C::kEnableOperation, S::kOperationEnabled},  // 16
      // Commands that are not transitions leave the state alone.
      {S::kSwitchOnDisabled, C::kEnableOperation, S::kSwitchOnDisabled},
      {S::kSwitchOnDisabled, C::kSwitchOn, S::kSwitchOnDisabled},
      {S::kFault, C::kShutdown, S::kFault},
      {S::kFault, C::kEnableOperation, S::kFault},
      {S::kQuickStopActive, C::kShutdown, S::kQuickStopActive},
      {S::kOperationEnabled, C::kFaultReset, S::kOperationEnabled},
  };
  for (const T& t : table) {
    EXPECT_EQ(co::next_state(t.from, t.cmd), t.to)
        << co::cia402_state_name(t.from) << " + cmd " << static_cast<int>(t.cmd);
  }
}

TEST(Cia402Transitions, MasterEnableSequence) {
  EXPECT_EQ(co::next_enable_controlword(Cia402State::kFault), 0x80);
  EXPECT_EQ(co::next_enable_controlword(Cia402State::kSwitchOnDisabled), 0x06);
  EXPECT_EQ(co::next_enable_controlword(Cia402State::kReadyToSwitchOn), 0x07);
  EXPECT_EQ(co::next_enable_controlword(Cia402State::kSwitchedOn), 0x0F);
  EXPECT_EQ(co::next_enable_controlword(Cia402State::kQuickStopActive), 0x00);
  // Following the master's sequence on the drive-side model reaches operation enabled.
  Cia402State s = Cia402State::kFault;
  std::uint16_t prev = 0;
  for (int i = 0; i < 6 && s != Cia402State::kOperationEnabled; ++i) {
    const std::uint16_t cw = co::next_enable_controlword(s);
    s = co::next_state(s, co::decode_controlword(cw, prev));
    prev = cw;
  }
  EXPECT_EQ(s, Cia402State::kOperationEnabled);
}

namespace {
/// An emulated drive driven directly by frames (no bus).
struct DirectDrive {
  std::vector<teleop::hal::CanFrame> sent;
  teleop::hal::sim::EmulatedDrive drive{
      teleop::hal::sim::DriveParams{.node = 5},
      [this](const teleop::hal::CanFrame& f) { sent.push_back(f); }};
  teleop::hal::TimeNs now{0};

  DirectDrive() {
    drive.power_on(now);
    advance(5'000'000);
    nmt(0x01);  // operational: RPDO2 (controlword, event) is processed
  }
  void advance(teleop::hal::TimeNs dt) {
    now += dt;
    drive.tick(now);
  }
  void nmt(std::uint8_t cmd) {
    teleop::hal::CanFrame f{};
    f.len = 2;
    f.data[0] = cmd;
    f.data[1] = 5;
    drive.handle(f, now);
  }
  void controlword(std::uint16_t cw) {
    // The default mapping of the emulator's RPDO1 is the controlword, event-driven.
    teleop::hal::CanFrame f{};
    f.id = 0x205;
    f.len = 2;
    (void)teleop::hal::can_put_le(f, 0, cw);
    drive.handle(f, now);
    advance(100'000);
  }
};
}  // namespace

TEST(EmulatedDriveStateMachine, BootsIntoSwitchOnDisabledWithBootUpMessage) {
  DirectDrive d;
  ASSERT_FALSE(d.sent.empty());
  EXPECT_EQ(d.sent.front().id, 0x705U);
  EXPECT_EQ(d.sent.front().data[0], 0x00);
  EXPECT_EQ(d.drive.state(), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(d.drive.nmt_state(), co::NmtState::kOperational);
}

TEST(EmulatedDriveStateMachine, AllTransitionsThroughControlwords) {
  DirectDrive d;
  auto& drv = d.drive;
  d.controlword(0x06);
  EXPECT_EQ(drv.state(), Cia402State::kReadyToSwitchOn);
  d.controlword(0x07);
  EXPECT_EQ(drv.state(), Cia402State::kSwitchedOn);
  d.controlword(0x0F);
  EXPECT_EQ(drv.state(), Cia402State::kOperationEnabled);
  d.controlword(0x07);  // 5: disable operation
  EXPECT_EQ(drv.state(), Cia402State::kSwitchedOn);
  d.controlword(0x06);  // 6
  EXPECT_EQ(drv.state(), Cia402State::kReadyToSwitchOn);
  d.controlword(0x00);  // 7
  EXPECT_EQ(drv.state(), Cia402State::kSwitchOnDisabled);
  d.controlword(0x06);
  d.controlword(0x07);
  d.controlword(0x0F);
  d.controlword(0x06);  // 8
  EXPECT_EQ(drv.state(), Cia402State::kReadyToSwitchOn);
  d.controlword(0x07);
  d.controlword(0x0F);
  d.controlword(0x00);  // 9
  EXPECT_EQ(drv.state(), Cia402State::kSwitchOnDisabled);
  d.controlword(0x06);
  d.controlword(0x07);
  d.controlword(0x02);  // 10 via quick stop
  EXPECT_EQ(drv.state(), Cia402State::kSwitchOnDisabled);
  d.controlword(0x06);
  d.controlword(0x07);
  d.controlword(0x0F);
  d.controlword(0x02);  // 11: quick stop
  EXPECT_EQ(drv.state(), Cia402State::kQuickStopActive);
  EXPECT_EQ(co::decode_statusword(drv.statusword()), Cia402State::kQuickStopActive);
  d.controlword(0x0F);  // 16 (quick stop option code 6 allows it)
  EXPECT_EQ(drv.state(), Cia402State::kOperationEnabled);
  d.controlword(0x02);
  d.controlword(0x00);  // 12
  EXPECT_EQ(drv.state(), Cia402State::kSwitchOnDisabled);
}

TEST(EmulatedDriveStateMachine, FaultResetNeedsARisingEdgeOfBit7) {
  DirectDrive d;
  d.controlword(0x80);  // bit 7 high while not in fault: nothing happens
  d.drive.inject_fault(0x2310);
  d.advance(100'000);
  ASSERT_EQ(d.drive.state(), Cia402State::kFault);
  bool emcy_seen = false;
  for (const auto& f : d.sent) {
    emcy_seen = emcy_seen || (f.id == 0x085 && f.data[0] == 0x10 && f.data[1] == 0x23);
  }
  EXPECT_TRUE(emcy_seen);
  d.controlword(0x80);  // bit 7 still high: no edge, stays in fault
  EXPECT_EQ(d.drive.state(), Cia402State::kFault);
  d.controlword(0x00);
  EXPECT_EQ(d.drive.state(), Cia402State::kFault);
  d.controlword(0x80);  // the edge
  EXPECT_EQ(d.drive.state(), Cia402State::kSwitchOnDisabled);
}

TEST(EmulatedDriveStateMachine, SlowPowerDownDelaysLeavingOperationEnabled) {
  // drivesim --slow-stop-ms 300: quick stop, then disable voltage, each shows after 300 ms.
  std::vector<teleop::hal::CanFrame> sent;
  teleop::hal::sim::EmulatedDrive drv{
      teleop::hal::sim::DriveParams{.node = 5, .power_down_delay_ns = 300'000'000},
      [&sent](const teleop::hal::CanFrame& f) { sent.push_back(f); }};
  teleop::hal::TimeNs now = 0;
  const auto advance = [&](teleop::hal::TimeNs dt) {
    now += dt;
    drv.tick(now);
  };
  const auto controlword = [&](std::uint16_t cw) {
    teleop::hal::CanFrame f{};
    f.id = 0x205;
    f.len = 2;
    (void)teleop::hal::can_put_le(f, 0, cw);
    drv.handle(f, now);
    advance(100'000);
  };
  drv.power_on(now);
  advance(5'000'000);
  teleop::hal::CanFrame start{};
  start.len = 2;
  start.data[0] = 0x01;
  start.data[1] = 5;
  drv.handle(start, now);
  controlword(0x06);  // enabling is not delayed
  controlword(0x07);
  controlword(0x0F);
  ASSERT_EQ(drv.state(), Cia402State::kOperationEnabled);
  controlword(0x02);  // quick stop
  EXPECT_EQ(drv.state(), Cia402State::kOperationEnabled);
  advance(150'000'000);
  controlword(0x02);  // the same command again keeps the running delay
  advance(100'000'000);
  EXPECT_EQ(drv.state(), Cia402State::kOperationEnabled);  // 250.2 ms after the command
  advance(50'000'000);
  EXPECT_EQ(drv.state(), Cia402State::kQuickStopActive);  // 300.2 ms
  controlword(0x00);  // disable voltage: out of quick stop active, delayed as well
  advance(299'000'000);
  EXPECT_EQ(drv.state(), Cia402State::kQuickStopActive);
  advance(1'000'000);
  EXPECT_EQ(drv.state(), Cia402State::kSwitchOnDisabled);
}
