// SDO client (master) against the emulator's SDO server on the in-memory bus: every abort path,
// the timeout, and PDO remapping with the standard procedure.
#include <gtest/gtest.h>

#include "drive_rig.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/canopen/sdo_client.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/emulated_drive_set.hpp"

namespace co = teleop::hal::canopen;
namespace hal = teleop::hal;
using teleop::hal::sim::DriveParams;
using teleop::hal::sim::EmulatedDriveSet;

namespace {
struct SdoRig : ::testing::Test {
  hal::SimClock clock{1'000'000};
  hal::InMemoryBus bus{clock};
  hal::InMemoryEndpoint& master = bus.add_endpoint(teleop::test::endpoint_config("master"));
  hal::InMemoryEndpoint& sim_ep = bus.add_endpoint(teleop::test::endpoint_config("drives"));
  EmulatedDriveSet drives;
  co::SimpleSdoPump pump{master};
  co::SdoClient sdo{master, clock, pump, std::chrono::milliseconds(50)};

  SdoRig() {
    drives.add_bus(sim_ep, {DriveParams{.node = 3}});
    pump.set_client(&sdo);
    (void)drives.attach(clock);
    clock.advance_ns(10'000'000);  // past the boot-up delay
  }
  ~SdoRig() override { drives.stop(); }

  /// Runs `fn`, expects an SdoError with `code`, returns its message.
  template <typename Fn>
  std::string expect_abort(Fn fn, std::uint32_t code) {
    try {
      fn();
    } catch (const co::SdoError& e) {
      EXPECT_EQ(e.abort_code(), code) << e.what();
      EXPECT_EQ(e.node(), 3);
      return e.what();
    }
    ADD_FAILURE() << "no SdoError";
    return {};
  }
};
}  // namespace

TEST_F(SdoRig, ExpeditedUploadAndDownloadRoundTrip) {
  EXPECT_EQ(sdo.upload(3, co::od::kDeviceType, 0, 4), 0x00020192U);
  sdo.download(3, co::od::kProducerHeartbeat, 0, 123, 2);
  EXPECT_EQ(sdo.upload(3, co::od::kProducerHeartbeat, 0, 2), 123U);
  sdo.download(3, co::od::kTargetPosition, 0, static_cast<std::uint32_t>(-5000), 4);
  EXPECT_EQ(sdo.upload_i32(3, co::od::kTargetPosition, 0), -5000);
  sdo.download(3, co::od::kInterpolationPeriod, 2, static_cast<std::uint8_t>(-4), 1);
  EXPECT_EQ(static_cast<std::int8_t>(sdo.upload(3, co::od::kInterpolationPeriod, 2, 1)), -4);
}

TEST_F(SdoRig, AbortNoSuchObject) {
  const auto msg = expect_abort([&] { (void)sdo.upload(3, 0x2345, 0); }, 0x06020000);
  EXPECT_NE(msg.find("node 3 object 0x2345:0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("object does not exist"), std::string::npos) << msg;
}

TEST_F(SdoRig, AbortNoSuchSubIndex) {
  expect_abort([&] { (void)sdo.upload(3, co::od::kIdentity, 9); }, 0x06090011);
  expect_abort([&] { sdo.download(3, co::od::kTpdoComm, 4, 0, 2); }, 0x06090011);
}

TEST_F(SdoRig, AbortReadOnlyAndWriteOnly) {
  expect_abort([&] { sdo.download(3, co::od::kStatusword, 0, 0, 2); }, 0x06010002);
  expect_abort([&] { sdo.download(3, co::od::kDeviceType, 0, 1, 4); }, 0x06010002);
  expect_abort([&] { (void)sdo.upload(3, 0x2000, 0); }, 0x06010001);
}

TEST_F(SdoRig, AbortWrongSize) {
  expect_abort([&] { sdo.download(3, co::od::kControlword, 0, 6, 4); }, 0x06070012);
  expect_abort([&] { sdo.download(3, co::od::kTargetPosition, 0, 6, 2); }, 0x06070013);
}

TEST_F(SdoRig, ClientDetectsSizeMismatchOnUpload) {
  // 0x6041 is U16: asking for 4 bytes is a type mismatch detected by the client.
  expect_abort([&] { (void)sdo.upload(3, co::od::kStatusword, 0, 4); }, 0x06070010);
}

TEST_F(SdoRig, AbortInvalidValue) {
  expect_abort([&] { sdo.download(3, co::od::kModesOfOperation, 0, 1, 1); }, 0x06090030);  // PP
  expect_abort([&] { sdo.download(3, co::od::kTpdoComm, 2, 245, 1); }, 0x06090030);
  // COB-ID change while the PDO is valid.
  expect_abort([&] { sdo.download(3, co::od::kTpdoComm, 1, 0x190, 4); }, 0x06090030);
}

TEST_F(SdoRig, AbortMappingWhileThePdoIsValid) {
  expect_abort([&] { sdo.download(3, co::od::kTpdoMap, 0, 0, 1); }, 0x08000022);
}

TEST_F(SdoRig, AbortNotMappableAndMappingTooLong) {
  sdo.download(3, co::od::kTpdoComm, 1, 0x183 | co::pdo_comm::kCobIdInvalid, 4);
  sdo.download(3, co::od::kTpdoMap, 0, 0, 1);
  expect_abort([&] { sdo.download(3, co::od::kTpdoMap, 1, 0x10000020, 4); }, 0x06040041);
  expect_abort([&] { sdo.download(3, co::od::kTpdoMap, 1, 0x60640010, 4); }, 0x06040041);  // size
  // RPDOs cannot map read-only objects.
  sdo.download(3, co::od::kRpdoComm, 1, 0x203 | co::pdo_comm::kCobIdInvalid, 4);
  sdo.download(3, co::od::kRpdoMap, 0, 0, 1);
  expect_abort([&] { sdo.download(3, co::od::kRpdoMap, 1, 0x60640020, 4); }, 0x06040041);
  // Three 32-bit objects = 96 bits > 64.
  for (std::uint8_t s = 1; s <= 3; ++s) {
    sdo.download(3, co::od::kTpdoMap, s, 0x60640020, 4);
  }
  expect_abort([&] { sdo.download(3, co::od::kTpdoMap, 0, 3, 1); }, 0x06040042);
  expect_abort([&] { sdo.download(3, co::od::kTpdoMap, 0, 9, 1); }, 0x06040042);
}

TEST_F(SdoRig, PdoRemappingStandardProcedure) {
  const std::uint16_t comm = co::od::kTpdoComm + 2;  // TPDO3, disabled by default
  const std::uint16_t map = co::od::kTpdoMap + 2;
  sdo.download(3, comm, 1, 0x383 | co::pdo_comm::kCobIdInvalid, 4);
  sdo.download(3, map, 0, 0, 1);
  sdo.download(3, map, 1, 0x60640020, 4);
  sdo.download(3, map, 2, 0x60410010, 4);
  sdo.download(3, map, 0, 2, 1);
  sdo.download(3, comm, 2, 1, 1);
  sdo.download(3, comm, 1, 0x383, 4);
  EXPECT_EQ(sdo.upload(3, map, 0, 1), 2U);
  EXPECT_EQ(sdo.upload(3, map, 1, 4), 0x60640020U);
  // Start the node and send a SYNC: TPDO3 comes out with 6 bytes in the new layout.
  hal::CanFrame nmt{};
  nmt.len = 2;
  nmt.data = {0x01, 3};
  ASSERT_EQ(master.send(nmt), hal::SendStatus::kOk);
  clock.advance_ns(1'000'000);
  hal::CanFrame sync{};
  sync.id = 0x080;
  ASSERT_EQ(master.send(sync), hal::SendStatus::kOk);
  clock.advance_ns(1'000'000);
  hal::CanFrame f{};
  bool seen = false;
  while (master.receive(f)) {
    if (f.id == 0x383) {
      seen = true;
      EXPECT_EQ(f.len, 6);
      std::uint16_t status = 0;
      EXPECT_TRUE(hal::can_get_le(f, 4, status));
      EXPECT_EQ(status, drives.drive(3)->statusword());
    }
  }
  EXPECT_TRUE(seen);
}

TEST_F(SdoRig, SegmentedRequestIsAbortedAsBadCommand) {
  // A segmented download initiate (0x21) is not supported by the emulator's server.
  hal::CanFrame f{};
  while (master.receive(f)) {  // boot-up message
  }
  f = hal::CanFrame{};
  f.id = 0x603;
  f.len = 8;
  f.data = {0x21, 0x08, 0x10, 0x00, 0x10, 0, 0, 0};
  ASSERT_EQ(master.send(f), hal::SendStatus::kOk);
  clock.advance_ns(1'000'000);
  hal::CanFrame r{};
  ASSERT_TRUE(master.receive(r));
  EXPECT_EQ(r.id, 0x583U);
  const auto m = co::decode_sdo(r);
  EXPECT_EQ(m.kind, co::SdoMessage::Kind::kAbort);
  EXPECT_EQ(m.value, 0x05040001U);
}

TEST_F(SdoRig, TimeoutWhenTheNodeIsSilentSendsAbortAndThrows) {
  drives.drive(3)->set_mute(true);
  const hal::TimeNs t0 = clock.now_ns();
  const auto msg = expect_abort([&] { (void)sdo.upload(3, co::od::kDeviceType, 0); }, 0x05040000);
  const hal::TimeNs waited = clock.now_ns() - t0;
  EXPECT_GE(waited, 50'000'000);
  EXPECT_LE(waited, 50'000'000 + co::SdoClient::kDefaultPollStepNs);
  EXPECT_NE(msg.find("timed out after 50 ms"), std::string::npos) << msg;
}

TEST_F(SdoRig, TimeoutOnUnknownNode) {
  try {
    (void)sdo.upload(9, co::od::kDeviceType, 0);
    FAIL();
  } catch (const co::SdoError& e) {
    EXPECT_EQ(e.abort_code(), 0x05040000U);
    EXPECT_EQ(e.node(), 9);
  }
}
