// CAN FD mode of the drive layer and the emulator: one RPDO per bus shared by its drives (CiA 301
// dummy mapping), on the in-memory bus in simulated time.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "drive_rig.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace co = teleop::hal::canopen;
using teleop::test::DriveRig;

namespace {

std::int32_t slot_value(const teleop::hal::CanFrame& f, int slot) {
  std::int32_t v = 0;
  EXPECT_TRUE(teleop::hal::can_get_le(f, static_cast<std::size_t>(4 * slot), v)) << "slot " << slot;
  return v;
}

co::DriveSystemConfig fd_on_bus0() {
  co::DriveSystemConfig cfg = teleop::test::six_drive_config();
  cfg.buses[0].fd = true;
  return cfg;
}

}  // namespace

TEST(DriveFd, FdLengthsFollowTheDlcTable) {
  EXPECT_EQ(co::can_fd_length(4), 4);
  EXPECT_EQ(co::can_fd_length(8), 8);
  EXPECT_EQ(co::can_fd_length(12), 12);
  EXPECT_EQ(co::can_fd_length(13), 16);
  EXPECT_EQ(co::can_fd_length(28), 32);
  EXPECT_EQ(co::can_fd_length(33), 48);
  EXPECT_EQ(co::can_fd_length(64), 64);
}

TEST(DriveFd, EveryDriveMapsItsOwnSlotAndDummiesElsewhere) {
  DriveRig rig(fd_on_bus0());
  rig.bring_up();
  // Bus 0 (FD): nodes 1-3 consume RPDO 0x201; drive k maps 0x607A at slot k, UNSIGNED32 dummies
  // at the other two slots. Bus 1 (classical) keeps one RPDO per drive.
  for (std::uint8_t node = 1; node <= 3; ++node) {
    auto& od = rig.drives.drive(node)->od();
    EXPECT_EQ(od.get(co::od::kRpdoComm, 1), 0x201U) << "node " << int{node};
    ASSERT_EQ(od.get(co::od::kRpdoMap, 0), 3U) << "node " << int{node};
    for (std::uint8_t s = 1; s <= 3; ++s) {
      EXPECT_EQ(od.get(co::od::kRpdoMap, s), s == node ? 0x607A0020U : 0x00070020U)
          << "node " << int{node} << " entry " << int{s};
    }
  }
  auto& od4 = rig.drives.drive(4)->od();
  EXPECT_EQ(od4.get(co::od::kRpdoComm, 1), 0x204U);
  EXPECT_EQ(od4.get(co::od::kRpdoMap, 0), 1U);
}

TEST(DriveFd, OneFdFramePerCycleCarriesTheBusTargetsAndEachDriveFollowsItsOwn) {
  DriveRig rig(fd_on_bus0());
  rig.bring_up();
  std::array<double, 6> target{};
  for (std::size_t j = 0; j < 6; ++j) {
    // Distinct steps per joint: a drive reading another drive's slot would go elsewhere.
    target[j] = rig.system->commanded_positions()[j] + 0.01 * static_cast<double>(j + 1);
  }
  (void)rig.tap(0);
  (void)rig.tap(1);
  (void)rig.next_cycle();
  ASSERT_EQ(rig.system->write_commands(target), 0);
  (void)rig.next_cycle();
  const auto frames0 = rig.tap(0);
  const auto frames1 = rig.tap(1);
  int fd_rpdos = 0;
  int classic_rpdos0 = 0;
  for (const auto& f : frames0) {
    if (f.id == 0x201U && f.fd) {
      ++fd_rpdos;
      EXPECT_EQ(f.len, 12);
      EXPECT_TRUE(f.brs);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(slot_value(f, k),
                  rig.system->joint_to_counts(k, target[static_cast<std::size_t>(k)]))
            << "slot " << k;
      }
    } else if (f.id >= 0x201U && f.id <= 0x203U) {
      ++classic_rpdos0;
    }
  }
  EXPECT_EQ(fd_rpdos, 1) << "one shared FD RPDO on the FD bus per cycle";
  EXPECT_EQ(classic_rpdos0, 0);
  int classic_rpdos1 = 0;
  for (const auto& f : frames1) {
    classic_rpdos1 += f.id >= 0x204U && f.id <= 0x206U && !f.fd ? 1 : 0;
  }
  EXPECT_EQ(classic_rpdos1, 3) << "the classical bus keeps one RPDO per drive";

  for (int k = 0; k < 300; ++k) {
    const auto& fb = rig.next_cycle();
    ASSERT_EQ(fb.faults.count, 0) << "cycle " << k << ": "
                                  << rig.system->describe(fb.faults.items[0]);
    (void)rig.system->write_commands(target);
  }
  const auto& fb = rig.next_cycle();
  for (std::size_t j = 0; j < 6; ++j) {
    EXPECT_NEAR(fb.positions[j], target[j], 2e-4) << "joint " << j;
  }
}

TEST(DriveFd, FdBusOnAClassicalChannelIsRefusedWithTheFix) {
  teleop::hal::SimClock clock;
  teleop::hal::InMemoryBus bus0(clock);
  teleop::hal::InMemoryBus bus1(clock);
  co::DriveSystemConfig cfg = fd_on_bus0();
  cfg.buses[0].interface = "mem0";
  cfg.buses[1].interface = "mem1";
  auto& ch0 = bus0.add_endpoint(teleop::test::endpoint_config("mem0", false));
  auto& ch1 = bus1.add_endpoint(teleop::test::endpoint_config("mem1", false));
  try {
    co::DriveSystem system(cfg, co::ChannelMap{{"bus0", &ch0}, {"bus1", &ch1}}, clock);
    FAIL() << "accepted an FD bus on a classical channel";
  } catch (const co::DriveConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bus 'bus0' has fd: true"), std::string::npos) << what;
    EXPECT_NE(what.find("mtu 72"), std::string::npos) << what;
  }
}

TEST(DriveFd, FdNeedsEventDrivenControlAndStatusWords) {
  co::DriveSystemConfig cfg = fd_on_bus0();
  cfg.control_status_cyclic = true;
  try {
    co::require_valid(cfg);
    FAIL() << "accepted fd with cyclic controlword";
  } catch (const co::DriveConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("control_status_cyclic: false"), std::string::npos)
        << e.what();
  }
}

TEST(DriveFd, ClassicalDriveRefusesAMappingLongerThanEightBytesFdDriveTakesIt) {
  // The emulator's checks on the dummy mapping (CiA 301): 12 bytes need an FD channel, dummies
  // only in RPDOs and only with the data type's size.
  for (const bool fd : {false, true}) {
    teleop::hal::sim::DriveParams p{};
    p.node = 1;
    p.fd = fd;
    teleop::hal::sim::EmulatedDrive drive(p, [](const teleop::hal::CanFrame&) {});
    auto& od = drive.od();
    ASSERT_EQ(od.sdo_write(co::od::kRpdoComm, 1, 0x80000201U, 4), 0U);
    ASSERT_EQ(od.sdo_write(co::od::kRpdoMap, 0, 0, 1), 0U);
    EXPECT_EQ(od.sdo_write(co::od::kRpdoMap, 1, 0x00070010U, 4), 0x06040041U)
        << "a dummy UNSIGNED32 of 16 bits is not mappable";
    ASSERT_EQ(od.sdo_write(co::od::kRpdoMap, 1, 0x00070020U, 4), 0U);
    ASSERT_EQ(od.sdo_write(co::od::kRpdoMap, 2, 0x607A0020U, 4), 0U);
    ASSERT_EQ(od.sdo_write(co::od::kRpdoMap, 3, 0x00070020U, 4), 0U);
    EXPECT_EQ(od.sdo_write(co::od::kRpdoMap, 0, 3, 1), fd ? 0U : 0x06040042U)
        << (fd ? "FD drive: 12 bytes fit" : "classical drive: 12 bytes exceed a frame");
    ASSERT_EQ(od.sdo_write(co::od::kTpdoComm, 1, 0x80000181U, 4), 0U);
    ASSERT_EQ(od.sdo_write(co::od::kTpdoMap, 0, 0, 1), 0U);
    EXPECT_EQ(od.sdo_write(co::od::kTpdoMap, 1, 0x00070020U, 4), 0x06040041U)
        << "no dummies in a TPDO";
  }
}
