// InMemoryBus timing model against the bit arithmetic of docs/reference.md#can-frame-bit-counts,
// overload -> lateness in simulated time, and single-threaded simulation through SimClock advance
// hooks.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"

namespace teleop::hal {
namespace {

using std::chrono_literals::operator""ms;

InMemoryBusConfig timed(std::uint32_t bitrate, CanStuffing stuffing, std::uint32_t data_rate = 0) {
  InMemoryBusConfig c;
  c.bitrates = {bitrate, data_rate};
  c.stuffing = stuffing;
  return c;
}

InMemoryEndpointConfig ep(const char* name, bool fd = false) {
  InMemoryEndpointConfig c;
  c.name = name;
  c.fd = fd;
  c.rx_capacity = 4096;
  return c;
}

CanFrame frame_of_len(std::uint32_t id, std::uint8_t len) {
  CanFrame f{};
  f.id = id;
  f.len = len;
  return f;
}

TEST(InMemoryBusTiming, FrameReceivableAfterItsBitTime) {
  for (const CanStuffing s : {CanStuffing::kNominal, CanStuffing::kWorstCase}) {
    SimClock clock(5'000'000);
    InMemoryBus bus(clock, timed(1'000'000, s));
    InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
    InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
    ASSERT_EQ(a.send(frame_of_len(0x181, 8)), SendStatus::kOk);
    const TimeNs bit_time = s == CanStuffing::kNominal ? 111'000 : 135'000;  // ISO 11898-1, n = 8
    EXPECT_EQ(bus.frame_time_ns(frame_of_len(0x181, 8)), bit_time);
    CanFrame f;
    clock.set_ns(5'000'000 + bit_time - 1);
    EXPECT_FALSE(b.receive(f)) << "still on the wire";
    clock.set_ns(5'000'000 + bit_time);
    ASSERT_TRUE(b.receive(f));
    EXPECT_EQ(f.timestamp_ns, 5'000'000 + bit_time);
  }
}

TEST(InMemoryBusTiming, FramesQueueBehindABusyBus) {
  SimClock clock(0);
  InMemoryBus bus(clock, timed(500'000, CanStuffing::kNominal));  // 2 us per bit
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b"));
  ASSERT_EQ(a.send(frame_of_len(0x100, 0)), SendStatus::kOk);  // 47 bits = 94 us
  ASSERT_EQ(b.send(frame_of_len(0x101, 4)), SendStatus::kOk);  // 79 bits = 158 us, after it
  ASSERT_EQ(a.send(frame_of_len(0x102, 8)), SendStatus::kOk);  // 111 bits = 222 us
  EXPECT_EQ(bus.busy_until_ns(), 94'000 + 158'000 + 222'000);
  clock.set_ns(1'000'000);  // bus idle again: the next frame starts when it is sent
  ASSERT_EQ(b.send(frame_of_len(0x103, 0)), SendStatus::kOk);
  CanFrame f;
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.timestamp_ns, 94'000);
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.timestamp_ns, 94'000 + 158'000 + 222'000);
  ASSERT_TRUE(a.receive(f));
  EXPECT_EQ(f.id, 0x101U);
  EXPECT_EQ(f.timestamp_ns, 94'000 + 158'000);
  EXPECT_FALSE(a.receive(f)) << "0x103 is still on the wire at t = 1 ms";
  clock.set_ns(1'094'000);
  ASSERT_TRUE(a.receive(f));
  EXPECT_EQ(f.timestamp_ns, 1'094'000);
  const InMemoryBusStats st = bus.stats();
  EXPECT_EQ(st.frames, 4U);
  EXPECT_EQ(st.busy_ns, 94'000 * 2 + 158'000 + 222'000);
  EXPECT_EQ(st.max_queue_delay_ns, 94'000 + 158'000);
}

// The cycle of docs/reference.md#can-bus-load: 1 SYNC + 6 RPDO + 6 TPDO every 1 ms at 1 Mbit/s, all
// queued at the cycle start. Returns the lateness [ns] of each cycle's SYNC (delivery - cycle
// start).
std::vector<TimeNs> sync_lateness(std::uint8_t pdo_len, CanStuffing s, int cycles) {
  SimClock clock(0);
  InMemoryBus bus(clock, timed(1'000'000, s));
  InMemoryEndpoint& master = bus.add_endpoint(ep("master"));
  InMemoryEndpoint& drives = bus.add_endpoint(ep("drives"));
  std::vector<TimeNs> lateness;
  for (int k = 0; k < cycles; ++k) {
    const TimeNs cycle_start = static_cast<TimeNs>(k) * 1'000'000;
    clock.sleep_until_ns(cycle_start);
    EXPECT_EQ(master.send(frame_of_len(0x080, 0)), SendStatus::kOk);
    for (std::uint32_t node = 1; node <= 6; ++node) {
      EXPECT_EQ(master.send(frame_of_len(0x200 + node, pdo_len)), SendStatus::kOk);
      EXPECT_EQ(drives.send(frame_of_len(0x180 + node, pdo_len)), SendStatus::kOk);
    }
  }
  clock.sleep_until_ns(static_cast<TimeNs>(cycles) * 10'000'000);
  CanFrame f;
  TimeNs prev = 0;
  int k = 0;
  while (drives.receive(f)) {
    EXPECT_GE(f.timestamp_ns, prev) << "delivery times are in bus order";
    prev = f.timestamp_ns;
    if (f.id == 0x080) {
      lateness.push_back(f.timestamp_ns - static_cast<TimeNs>(k++) * 1'000'000);
    }
  }
  return lateness;
}

TEST(InMemoryBusTiming, OverloadShowsUpAsGrowingLateness) {
  constexpr int kCycles = 20;
  // 4 B / 4 B nominal: 995 bit times per 1000 -> fits; every SYNC is 47 us after its cycle start.
  const std::vector<TimeNs> fits = sync_lateness(4, CanStuffing::kNominal, kCycles);
  ASSERT_EQ(fits.size(), static_cast<std::size_t>(kCycles));
  for (const TimeNs l : fits) {
    EXPECT_EQ(l, 47'000);
  }
  // 6 B / 6 B nominal: 47 + 12 * 95 = 1187 bit times per 1000 (118.7 %) -> each
  // cycle's SYNC goes out 187 us later than the last one's.
  const std::vector<TimeNs> over = sync_lateness(6, CanStuffing::kNominal, kCycles);
  ASSERT_EQ(over.size(), static_cast<std::size_t>(kCycles));
  for (int k = 0; k < kCycles; ++k) {
    EXPECT_EQ(over[static_cast<std::size_t>(k)], 47'000 + k * 187'000) << "cycle " << k;
  }
  // 4 B / 4 B worst-case stuffing: 1195 bit times -> 195 us more per cycle (SYNC = 55 bits).
  const std::vector<TimeNs> worst = sync_lateness(4, CanStuffing::kWorstCase, kCycles);
  ASSERT_EQ(worst.size(), static_cast<std::size_t>(kCycles));
  for (int k = 0; k < kCycles; ++k) {
    EXPECT_EQ(worst[static_cast<std::size_t>(k)], 55'000 + k * 195'000) << "cycle " << k;
  }
}

TEST(InMemoryBusTiming, BacklogLimitRefusesSends) {
  SimClock clock(0);
  InMemoryBusConfig cfg = timed(1'000'000, CanStuffing::kNominal);
  cfg.max_backlog_ns = 500'000;
  InMemoryBus bus(clock, cfg);
  InMemoryEndpoint& a = bus.add_endpoint(ep("a"));
  (void)bus.add_endpoint(ep("b"));
  // 111 us per frame: frames 1..5 start at 0..444 us (backlog <= 500 us); the 6th would wait
  // 555 us and is refused.
  int ok = 0;
  for (int i = 0; i < 8; ++i) {
    ok += a.send(frame_of_len(0x300, 8)) == SendStatus::kOk ? 1 : 0;
  }
  EXPECT_EQ(ok, 5);
  EXPECT_EQ(a.counters().tx_queue_full, 3U);
  EXPECT_EQ(a.counters().sent, 5U);
  EXPECT_EQ(bus.stats().backlog_refused, 3U);
}

TEST(InMemoryBusTiming, FdFrameUsesBothBitRates) {
  SimClock clock(0);
  InMemoryBus bus(clock, timed(1'000'000, CanStuffing::kNominal, 5'000'000));
  InMemoryEndpoint& a = bus.add_endpoint(ep("a", true));
  InMemoryEndpoint& b = bus.add_endpoint(ep("b", true));
  CanFrame f = frame_of_len(0x300, 48);
  f.fd = true;
  f.brs = true;
  ASSERT_EQ(a.send(f), SendStatus::kOk);
  // 30 bits at 1 Mbit/s + (37 + 8 * 48) bits at 5 Mbit/s = 30 us + 84.2 us.
  clock.set_ns(114'199);
  EXPECT_FALSE(b.receive(f));
  clock.set_ns(114'200);
  EXPECT_TRUE(b.receive(f));
}

// A drive emulator stepped by the clock's advance hook: answers each SDO request 0x601 with 0x581.
struct HookResponder {
  InMemoryEndpoint* ep{nullptr};
  static void on_advance(void* ctx, TimeNs /*now*/) {
    auto* self = static_cast<HookResponder*>(ctx);
    CanFrame f;
    while (self->ep->receive(f)) {
      if (f.id == 0x601) {
        (void)self->ep->send(make_can_frame(0x581, {0x43, 0x00, 0x10, 0x00, 1, 2, 3, 4}));
      }
    }
  }
};

TEST(InMemoryBusTiming, SingleThreadedSimulationThroughClockHooks) {
  SimClock clock(0);
  InMemoryBusConfig cfg = timed(1'000'000, CanStuffing::kNominal);
  cfg.poll_slice_ns = 50'000;
  InMemoryBus bus(clock, cfg);
  InMemoryEndpoint& master = bus.add_endpoint(ep("master"));
  HookResponder drive{&bus.add_endpoint(ep("drive"))};
  ASSERT_TRUE(clock.add_advance_hook(&HookResponder::on_advance, &drive));
  ASSERT_EQ(master.send(make_can_frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0})),
            SendStatus::kOk);
  // The request is on the wire until 111 us; the hook sees it at the 150 us step and answers; the
  // answer (111 us) arrives at 261 us, where wait_readable stops advancing time.
  ASSERT_TRUE(master.wait_readable(10ms));
  EXPECT_EQ(clock.now_ns(), 261'000);
  CanFrame f;
  ASSERT_TRUE(master.receive(f));
  EXPECT_EQ(f.id, 0x581U);
  EXPECT_EQ(f.timestamp_ns, 261'000);
  // Nothing more arrives: wait_readable advances simulated time to its timeout and says so.
  EXPECT_FALSE(master.wait_readable(2ms));
  EXPECT_EQ(clock.now_ns(), 2'261'000);
  clock.remove_advance_hooks(&drive);
}

}  // namespace
}  // namespace teleop::hal
