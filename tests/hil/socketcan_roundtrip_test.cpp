// HIL (inside user-mode Linux): SocketCanChannel on vcan0/vcan1 — classical and FD round trips,
// filters, timestamps on CLOCK_MONOTONIC and monotonic, error frames decoded, open errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

#include "alloc_counter.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal {
namespace {

using std::chrono_literals::operator""ms;
using ::testing::HasSubstr;

TimeNs mono_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

SocketCanConfig config(const char* ifc, CanFdMode fd, std::vector<CanFilter> filters = {}) {
  SocketCanConfig c;
  c.interface = ifc;
  c.fd = fd;
  c.filters = std::move(filters);
  return c;
}

bool receive_within(CanChannel& ch, CanFrame& f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (ch.receive(f)) {
      return true;
    }
    (void)ch.wait_readable(10ms);
  }
  return ch.receive(f);
}

class SocketCanHil : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* in_uml = std::getenv("TELEOP_IN_UML");
    ASSERT_TRUE(in_uml != nullptr && std::string(in_uml) == "1")
        << "this test needs kernel CAN: run it through tests/hil/uml-run (ctest -L hil)";
  }
};

TEST_F(SocketCanHil, ClassicalRoundTripWithFilters) {
  SocketCanChannel tx(config("vcan0", CanFdMode::kOff));
  // rx takes TPDO1 of any node (0x180/0x780) and the extended id 0x18FF0001 only.
  SocketCanChannel rx(
      config("vcan0", CanFdMode::kOff,
             {CanFilter{0x180, 0x780, false}, CanFilter{0x18FF0001, 0x1FFFFFFF, true}}));
  EXPECT_EQ(tx.interface_mtu(), 72);
  EXPECT_FALSE(tx.fd_enabled());
  EXPECT_EQ(tx.name(), "vcan0");

  const TimeNs t0 = mono_now();
  std::vector<std::uint32_t> sent_ids = {0x181, 0x201, 0x1FF, 0x080, 0x18FF0001, 0x18FF0002};
  for (const std::uint32_t id : sent_ids) {
    CanFrame f = make_can_frame(id, {0xDE, 0xAD, 0xBE, 0xEF, static_cast<std::uint8_t>(id)}, false,
                                id > 0x7FF);
    ASSERT_EQ(tx.send(f), SendStatus::kOk) << std::hex << id;
  }
  CanFrame rtr = make_can_frame(0x185, {});
  rtr.rtr = true;
  rtr.len = 4;
  ASSERT_EQ(tx.send(rtr), SendStatus::kOk);

  std::vector<CanFrame> got;
  CanFrame f;
  while (receive_within(rx, f, 200ms)) {
    got.push_back(f);
  }
  const TimeNs t1 = mono_now();
  ASSERT_EQ(got.size(), 4U);
  EXPECT_EQ(got[0].id, 0x181U);
  EXPECT_EQ(got[1].id, 0x1FFU);
  EXPECT_EQ(got[2].id, 0x18FF0001U);
  EXPECT_TRUE(got[2].extended);
  EXPECT_FALSE(got[0].extended);
  EXPECT_EQ(got[3].id, 0x185U);
  EXPECT_TRUE(got[3].rtr);
  EXPECT_EQ(got[3].len, 4);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(got[i].len, 5);
    EXPECT_EQ(got[i].data[0], 0xDE);
    EXPECT_EQ(got[i].data[4], static_cast<std::uint8_t>(got[i].id));
    EXPECT_FALSE(got[i].fd);
  }
  TimeNs prev = 0;
  for (const CanFrame& g : got) {
    EXPECT_GE(g.timestamp_ns, t0 - 1'000'000) << "stamp on CLOCK_MONOTONIC, after the send";
    EXPECT_LE(g.timestamp_ns, t1) << "stamp never in the future";
    EXPECT_GE(g.timestamp_ns, prev) << "stamps are monotonic";
    prev = g.timestamp_ns;
  }
  EXPECT_EQ(tx.counters().sent, 7U);
  EXPECT_EQ(rx.counters().received, 4U);
  EXPECT_EQ(rx.counters().dropped, 0U);
  CanFrame none;
  EXPECT_FALSE(tx.receive(none)) << "own frames are not received";
}

TEST_F(SocketCanHil, FdRoundTripAndClassicalListenersSeeNoFd) {
  SocketCanChannel a(config("vcan0", CanFdMode::kRequired));
  SocketCanChannel b(config("vcan0", CanFdMode::kIfAvailable, {CanFilter{0x300, 0x7F0, false}}));
  SocketCanChannel classic(config("vcan0", CanFdMode::kOff));
  ASSERT_TRUE(a.fd_enabled());
  ASSERT_TRUE(b.fd_enabled());
  CanFrame big{};
  big.id = 0x301;
  big.fd = true;
  big.brs = true;
  big.len = 64;
  for (std::uint8_t i = 0; i < 64; ++i) {
    big.data[i] = static_cast<std::uint8_t>(i * 3);
  }
  ASSERT_EQ(a.send(big), SendStatus::kOk);
  CanFrame small = make_can_frame(0x302, {1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_EQ(a.send(small), SendStatus::kOk);
  CanFrame f;
  ASSERT_TRUE(receive_within(b, f, 500ms));
  EXPECT_TRUE(f.fd);
  EXPECT_TRUE(f.brs);
  EXPECT_EQ(f.len, 64);
  EXPECT_EQ(std::memcmp(f.data.data(), big.data.data(), 64), 0);
  ASSERT_TRUE(receive_within(b, f, 500ms));
  EXPECT_FALSE(f.fd) << "a classical frame stays classical on an FD socket";
  EXPECT_EQ(f.id, 0x302U);
  // The classical socket gets the classical frame only.
  ASSERT_TRUE(receive_within(classic, f, 500ms));
  EXPECT_EQ(f.id, 0x302U);
  EXPECT_FALSE(receive_within(classic, f, 100ms));
  EXPECT_EQ(classic.send(big), SendStatus::kInvalid) << "FD frame on a classical channel";
}

TEST_F(SocketCanHil, TimestampsFollowSendTimes) {
  SocketCanChannel tx(config("vcan1", CanFdMode::kOff));
  SocketCanChannel rx(config("vcan1", CanFdMode::kOff));
  std::vector<TimeNs> send_times;
  std::vector<TimeNs> stamps;
  for (int i = 0; i < 20; ++i) {
    send_times.push_back(mono_now());
    ASSERT_EQ(tx.send(make_can_frame(0x100, {static_cast<std::uint8_t>(i)})), SendStatus::kOk);
    CanFrame f;
    ASSERT_TRUE(receive_within(rx, f, 500ms));
    EXPECT_EQ(f.data[0], i);
    stamps.push_back(f.timestamp_ns);
    timespec pause{0, 2'000'000};
    nanosleep(&pause, nullptr);
  }
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    // vcan delivers at once: the kernel stamp lies between the send and now, up to the error of
    // the realtime-monotonic offset (well under 1 ms).
    EXPECT_GE(stamps[i], send_times[i] - 1'000'000) << i;
    if (i > 0) {
      EXPECT_GT(stamps[i], stamps[i - 1]) << "2 ms apart, so strictly increasing";
      EXPECT_GE(stamps[i] - stamps[i - 1], 1'000'000) << i;
    }
  }
}

TEST_F(SocketCanHil, QueuedFramesKeepTheirStampsWithoutReMeasuringTheOffset) {
  // 20 frames 2 ms apart wait in the queue and are taken in one batch: each keeps its own kernel
  // stamp (converted to CLOCK_MONOTONIC), and the offset is measured once, not once per frame
  // that waited (inside UML each measurement is three ~50 us clock reads).
  SocketCanChannel tx(config("vcan1", CanFdMode::kOff));
  SocketCanChannel rx(config("vcan1", CanFdMode::kOff));
  std::vector<TimeNs> send_times;
  for (int i = 0; i < 20; ++i) {
    send_times.push_back(mono_now());
    ASSERT_EQ(tx.send(make_can_frame(0x100, {static_cast<std::uint8_t>(i)})), SendStatus::kOk);
    timespec pause{0, 2'000'000};
    nanosleep(&pause, nullptr);
  }
  std::array<CanFrame, 32> in{};
  ASSERT_EQ(rx.receive_batch(in), 20U);
  EXPECT_EQ(rx.stamp_offset_measurements(), 1U);
  for (std::size_t i = 0; i < 20; ++i) {
    EXPECT_EQ(in[i].data[0], i);
    EXPECT_GE(in[i].timestamp_ns, send_times[i] - 1'000'000) << i;
    EXPECT_LE(in[i].timestamp_ns, send_times[i] + 1'000'000) << i << ": the send time, not now";
  }
}

TEST_F(SocketCanHil, ErrorFramesAreDecoded) {
  SocketCanChannel rx(config("vcan0", CanFdMode::kOff, {CanFilter{0x7FF, 0x7FF, false}}));
  // Error frames are not subject to CAN_RAW_FILTER; inject them with a plain raw socket (vcan
  // passes any can_id through).
  const int raw = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(raw, 0);
  ifreq ifr{};
  std::strcpy(ifr.ifr_name, "vcan0");
  ASSERT_EQ(ioctl(raw, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ASSERT_EQ(bind(raw, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  auto inject = [raw](std::uint32_t klass, std::uint8_t crtl) {
    can_frame e{};
    e.can_id = CAN_ERR_FLAG | klass;
    e.len = CAN_ERR_DLC;
    e.data[1] = crtl;
    ASSERT_EQ(write(raw, &e, sizeof(e)), static_cast<ssize_t>(sizeof(e)));
  };
  CanFrame f;
  inject(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  (void)rx.wait_readable(500ms);
  EXPECT_FALSE(rx.receive(f)) << "error frames are not data frames";
  EXPECT_EQ(rx.bus_state(), BusState::kErrorPassive);
  EXPECT_EQ(rx.take_errors(), kCanErrPassive);
  inject(CAN_ERR_BUSOFF, 0);
  (void)rx.wait_readable(500ms);
  EXPECT_FALSE(rx.receive(f));
  EXPECT_EQ(rx.bus_state(), BusState::kBusOff);
  EXPECT_EQ(rx.send(make_can_frame(0x7FF, {})), SendStatus::kBusOff) << "bus-off: nothing sent";
  inject(CAN_ERR_RESTARTED, 0);
  (void)rx.wait_readable(500ms);
  EXPECT_FALSE(rx.receive(f));
  EXPECT_EQ(rx.bus_state(), BusState::kErrorActive);
  EXPECT_EQ(rx.take_errors(), kCanErrBusOff | kCanErrRestarted);
  EXPECT_EQ(rx.counters().error_frames, 3U);
  EXPECT_EQ(close(raw), 0);
}

TEST_F(SocketCanHil, SendAndReceiveDoNotAllocate) {
  SocketCanChannel tx(config("vcan1", CanFdMode::kRequired));
  SocketCanChannel rx(config("vcan1", CanFdMode::kRequired, {CanFilter{0x200, 0x700, false}}));
  CanFrame fd_frame = make_can_frame(0x201, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, true);
  fd_frame.brs = true;
  const CanFrame classic = make_can_frame(0x202, {1, 2, 3, 4, 5, 6, 7, 8});
  int received = 0;
  const teleop::test::AllocationScope scope;
  for (int i = 0; i < 500; ++i) {
    if (tx.send(i % 2 == 0 ? fd_frame : classic) != SendStatus::kOk) {
      break;
    }
    CanFrame f;
    (void)rx.wait_readable(100ms);
    while (rx.receive(f)) {
      ++received;
    }
    (void)rx.take_errors();
    (void)rx.counters();
  }
  EXPECT_EQ(scope.allocations(), 0U) << "send/receive/wait_readable are real-time paths";
  EXPECT_EQ(received, 500);
  EXPECT_EQ(tx.counters().sent, 500U);
}

TEST_F(SocketCanHil, BatchesRoundTripWithoutAllocating) {
  SocketCanChannel tx(config("vcan0", CanFdMode::kOff));
  SocketCanChannel rx(config("vcan0", CanFdMode::kOff));
  std::array<CanFrame, 7> frames{};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i] = make_can_frame(static_cast<std::uint32_t>(0x180 + i), {1, 2, 3, 4});
  }
  std::array<CanFrame, 32> in{};
  std::size_t received = 0;
  {
    const teleop::test::AllocationScope scope;
    for (int cycle = 0; cycle < 200; ++cycle) {
      SendStatus status = SendStatus::kError;
      ASSERT_EQ(tx.send_batch(frames, status), frames.size());
      ASSERT_EQ(status, SendStatus::kOk);
      (void)rx.wait_readable(100ms);
      received += rx.receive_batch(in);
    }
    EXPECT_EQ(scope.allocations(), 0U) << "send_batch/receive_batch are real-time paths";
  }
  EXPECT_EQ(received, 200U * frames.size());
  EXPECT_EQ(rx.receive_batch(in), 0U) << "nothing left";
}

TEST_F(SocketCanHil, OpenErrorsNameTheInterfaceAndTheFix) {
  // Missing interface.
  try {
    SocketCanChannel ch(config("vcan9", CanFdMode::kOff));
    FAIL() << "vcan9 does not exist";
  } catch (const CanError& e) {
    EXPECT_EQ(e.code(), CanErrorCode::kNoSuchInterface);
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("interface 'vcan9' not found: create it with `ip link add dev vcan9 "
                          "type vcan && ip link set up vcan9`"));
  }
  // Not a CAN interface.
  try {
    SocketCanChannel ch(config("lo", CanFdMode::kOff));
    FAIL() << "lo is not CAN";
  } catch (const CanError& e) {
    EXPECT_EQ(e.code(), CanErrorCode::kNotCanInterface) << e.what();
  }
  // A classical-only (mtu 16) interface that is down.
  ASSERT_EQ(std::system("ip link add dev vcan7 type vcan && ip link set dev vcan7 mtu 16"), 0);
  try {
    SocketCanChannel ch(config("vcan7", CanFdMode::kOff));
    FAIL() << "vcan7 is down";
  } catch (const CanError& e) {
    EXPECT_EQ(e.code(), CanErrorCode::kInterfaceDown);
    EXPECT_THAT(std::string(e.what()), HasSubstr("ip link set up vcan7"));
  }
  ASSERT_EQ(std::system("ip link set up vcan7"), 0);
  try {
    SocketCanChannel ch(config("vcan7", CanFdMode::kRequired));
    FAIL() << "vcan7 has mtu 16";
  } catch (const CanError& e) {
    EXPECT_EQ(e.code(), CanErrorCode::kFdNotSupported);
    EXPECT_THAT(std::string(e.what()), HasSubstr("MTU is 16"));
  }
  SocketCanChannel fallback(config("vcan7", CanFdMode::kIfAvailable));
  EXPECT_FALSE(fallback.fd_enabled());
  EXPECT_EQ(fallback.interface_mtu(), 16);
}

}  // namespace
}  // namespace teleop::hal
