// InMemoryBus semantics: delivery to other endpoints only, filters, FD, ordering, overflow,
// faults, allocation-free send/receive.
#include "teleop/hal/can/in_memory_bus.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "alloc_counter.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/can_error.hpp"

namespace teleop::hal {
namespace {

using std::chrono_literals::operator""ms;

InMemoryEndpointConfig ep(const char* name, bool fd = false, std::vector<CanFilter> filters = {},
                          std::size_t capacity = 64) {
  InMemoryEndpointConfig c;
  c.name = name;
  c.fd = fd;
  c.filters = std::move(filters);
  c.rx_capacity = capacity;
  return c;
}

TEST(InMemoryBus, DeliversToOthersNotToSender) {
  SimClock clock(1000);
  InMemoryBus bus(clock);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
  InMemoryEndpoint& c = bus.add_endpoint(ep("c"));
  ASSERT_EQ(a.send(make_can_frame(0x123, {1, 2, 3})), SendStatus::kOk);
  CanFrame f;
  EXPECT_FALSE(a.receive(f)) << "own frames must not loop back";
  for (InMemoryEndpoint* rx : {&b, &c}) {
    ASSERT_TRUE(rx->receive(f)) << rx->name();
    EXPECT_EQ(f.id, 0x123U);
    EXPECT_EQ(f.len, 3);
    EXPECT_EQ(f.data[2], 3);
    EXPECT_EQ(f.timestamp_ns, 1000) << "without timing the stamp is the send time";
    EXPECT_FALSE(rx->receive(f));
  }
  EXPECT_EQ(a.counters().sent, 1U);
  EXPECT_EQ(b.counters().received, 1U);
  EXPECT_EQ(a.name(), "a");
}

TEST(InMemoryBus, FiltersSelectFrames) {
  SimClock clock;
  InMemoryBus bus(clock);
  InMemoryEndpoint& tx = bus.add_endpoint(ep("tx"));
  // Accept TPDO1 of nodes 1..127 (0x180/0x780) and exactly the extended id 0x1ABCDE.
  InMemoryEndpoint& rx = bus.add_endpoint(
      ep("rx", false, {CanFilter{0x180, 0x780, false}, CanFilter{0x1ABCDE, 0x1FFFFFFF, true}}));
  for (const std::uint32_t id : {0x080U, 0x181U, 0x1FFU, 0x201U, 0x581U}) {
    ASSERT_EQ(tx.send(make_can_frame(id, {0})), SendStatus::kOk);
  }
  ASSERT_EQ(tx.send(make_can_frame(0x1ABCDE, {0}, false, true)), SendStatus::kOk);
  ASSERT_EQ(tx.send(make_can_frame(0x1ABCDF, {0}, false, true)), SendStatus::kOk);
  ASSERT_EQ(tx.send(make_can_frame(0x181, {0}, false, true)), SendStatus::kOk);  // wrong format
  std::vector<std::uint32_t> got;
  CanFrame f;
  while (rx.receive(f)) {
    got.push_back(f.id);
  }
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x181, 0x1FF, 0x1ABCDE}));
  EXPECT_EQ(rx.counters().dropped, 0U) << "filtered frames are not drops";
}

TEST(InMemoryBus, FdOnlyBetweenFdEndpoints) {
  SimClock clock;
  InMemoryBus bus(clock);
  InMemoryEndpoint& fd_a = bus.add_endpoint(ep("fd_a", true));
  InMemoryEndpoint& fd_b = bus.add_endpoint(ep("fd_b", true));
  InMemoryEndpoint& classic = bus.add_endpoint(ep("classic", false));
  CanFrame big = make_can_frame(0x300, {});
  big.fd = true;
  big.brs = true;
  big.len = 48;
  for (std::uint8_t i = 0; i < 48; ++i) {
    big.data[i] = i;
  }
  EXPECT_EQ(classic.send(big), SendStatus::kInvalid);
  ASSERT_EQ(fd_a.send(big), SendStatus::kOk);
  CanFrame f;
  ASSERT_TRUE(fd_b.receive(f));
  EXPECT_TRUE(f.fd);
  EXPECT_TRUE(f.brs);
  EXPECT_EQ(f.len, 48);
  EXPECT_EQ(f.data[47], 47);
  EXPECT_FALSE(classic.receive(f)) << "a classical endpoint does not see FD frames";
  // Classical frames reach everyone.
  ASSERT_EQ(fd_a.send(make_can_frame(0x80, {})), SendStatus::kOk);
  EXPECT_TRUE(classic.receive(f));
  EXPECT_TRUE(fd_b.receive(f));
  EXPECT_TRUE(fd_b.fd_enabled());
  EXPECT_FALSE(classic.fd_enabled());
  // Invalid frames are refused.
  CanFrame bad = make_can_frame(0x800, {});
  EXPECT_EQ(fd_a.send(bad), SendStatus::kInvalid);
  bad = make_can_frame(0x100, {});
  bad.fd = true;
  bad.len = 13;
  EXPECT_EQ(fd_a.send(bad), SendStatus::kInvalid);
  EXPECT_EQ(fd_a.counters().sent, 2U);
}

TEST(InMemoryBus, OrderIsSendOrderAndOverflowIsCounted) {
  SimClock clock;
  InMemoryBus bus(clock);
  InMemoryEndpoint& tx = bus.add_endpoint(ep("tx"));
  InMemoryEndpoint& rx = bus.add_endpoint(ep("rx", false, {}, 8));
  for (std::uint8_t i = 0; i < 12; ++i) {
    ASSERT_EQ(tx.send(make_can_frame(0x200, {i})), SendStatus::kOk);
  }
  EXPECT_EQ(rx.counters().dropped, 4U);
  CanFrame f;
  for (std::uint8_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(rx.receive(f));
    EXPECT_EQ(f.data[0], i) << "oldest frames are kept, newest dropped";
  }
  EXPECT_FALSE(rx.receive(f));
  // The queue is usable again after draining, across the wrap-around.
  for (std::uint8_t round = 0; round < 5; ++round) {
    for (std::uint8_t i = 0; i < 6; ++i) {
      ASSERT_EQ(tx.send(make_can_frame(0x200, {round, i})), SendStatus::kOk);
    }
    for (std::uint8_t i = 0; i < 6; ++i) {
      ASSERT_TRUE(rx.receive(f));
      EXPECT_EQ(f.data[0], round);
      EXPECT_EQ(f.data[1], i);
    }
  }
  EXPECT_EQ(rx.counters().dropped, 4U);
  EXPECT_EQ(rx.counters().received, 38U);
}

TEST(InMemoryBus, FaultHooks) {
  SimClock clock;
  InMemoryBus bus(clock);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
  EXPECT_EQ(a.bus_state(), BusState::kErrorActive);
  EXPECT_EQ(a.take_errors(), kCanErrNone);

  a.force_bus_state(BusState::kErrorPassive);
  EXPECT_EQ(a.bus_state(), BusState::kErrorPassive);
  EXPECT_EQ(a.take_errors(), kCanErrPassive);
  EXPECT_EQ(a.take_errors(), kCanErrNone) << "take_errors clears";
  EXPECT_EQ(a.send(make_can_frame(0x1, {})), SendStatus::kOk) << "error passive still sends";

  a.force_bus_state(BusState::kBusOff);
  EXPECT_EQ(a.send(make_can_frame(0x2, {})), SendStatus::kBusOff);
  ASSERT_EQ(b.send(make_can_frame(0x3, {})), SendStatus::kOk);
  CanFrame f;
  EXPECT_FALSE(a.receive(f)) << "a bus-off controller receives nothing";
  a.force_bus_state(BusState::kErrorActive);
  EXPECT_EQ(a.take_errors(), kCanErrBusOff | kCanErrRestarted);

  b.inject_errors(kCanErrAck | kCanErrTxTimeout);
  EXPECT_EQ(b.take_errors(), kCanErrAck | kCanErrTxTimeout);
  EXPECT_EQ(a.counters().error_frames, 3U);
  EXPECT_EQ(b.counters().error_frames, 1U);
  // b got frame 0x1 only (0x2 was never sent).
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.id, 0x1U);
  EXPECT_FALSE(b.receive(f));
}

TEST(InMemoryBus, PulledCable) {
  SimClock clock;
  InMemoryBus bus(clock);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
  a.set_connected(false);
  EXPECT_FALSE(a.connected());
  EXPECT_EQ(a.send(make_can_frame(0x701, {0x05})), SendStatus::kOk);
  EXPECT_EQ(a.take_errors(), kCanErrAck) << "nobody acknowledges a detached controller";
  ASSERT_EQ(b.send(make_can_frame(0x702, {0x05})), SendStatus::kOk);
  CanFrame f;
  EXPECT_FALSE(b.receive(f)) << "a's frame reached nobody";
  EXPECT_FALSE(a.receive(f)) << "a detached endpoint receives nothing";
  a.set_connected(true);
  ASSERT_EQ(a.send(make_can_frame(0x703, {})), SendStatus::kOk);
  EXPECT_EQ(a.take_errors(), kCanErrNone);
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.id, 0x703U);
}

TEST(InMemoryBus, SendAndReceiveDoNotAllocate) {
  SimClock clock;
  InMemoryBusConfig cfg;
  cfg.bitrates.nominal_bps = 1'000'000;
  InMemoryBus bus(clock, cfg);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a", true, {CanFilter{0x100, 0x700, false}}));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b", true, {CanFilter{0x100, 0x700, false}}));
  CanFrame f;
  const teleop::test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    (void)a.send(make_can_frame(0x101, {1, 2, 3, 4, 5, 6, 7, 8}));
    (void)b.send(make_can_frame(0x102, {1}));
    clock.advance_ns(200'000);
    (void)a.receive(f);
    (void)b.receive(f);
    (void)a.take_errors();
    (void)a.counters();
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(a.counters().received, 1000U);
  EXPECT_EQ(b.counters().received, 1000U);
}

TEST(InMemoryBus, EndpointLimits) {
  SimClock clock;
  InMemoryBus bus(clock);
  EXPECT_THROW((void)bus.add_endpoint(ep("zero", false, {}, 0)), CanError);
  for (std::size_t i = 0; i < InMemoryBus::kMaxEndpoints; ++i) {
    (void)bus.add_endpoint(ep("e"));
  }
  EXPECT_THROW((void)bus.add_endpoint(ep("one too many")), CanError);
}

TEST(InMemoryBus, RealTimePollWaitTimesOutAndSeesFrames) {
  MonotonicClock clock;
  InMemoryBusConfig cfg;
  cfg.wait_mode = InMemoryWaitMode::kRealTimePoll;
  InMemoryBus bus(clock, cfg);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
  const TimeNs t0 = clock.now_ns();
  EXPECT_FALSE(b.wait_readable(5ms));
  EXPECT_GE(clock.now_ns() - t0, 5'000'000);
  ASSERT_EQ(a.send(make_can_frame(0x10, {})), SendStatus::kOk);
  EXPECT_TRUE(b.wait_readable(5ms));
}

}  // namespace
}  // namespace teleop::hal
