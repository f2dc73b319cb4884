// InMemoryBus across threads: several producers, no loss and no reordering per sender.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"

namespace teleop::hal {
namespace {

struct StressResult {
  std::uint64_t received{0};
  std::uint64_t dropped{0};
  std::uint64_t out_of_order{0};
  std::vector<std::uint32_t> last_seq;
};

// `senders` threads each send `per_sender` frames (payload = sender index + sequence number) to
// one receiver thread with `capacity` queue slots; a second receiver takes only sender 0's id.
StressResult stress(int senders, std::uint32_t per_sender, std::size_t capacity, bool timed) {
  MonotonicClock clock;
  InMemoryBusConfig cfg;
  if (timed) {
    cfg.bitrates.nominal_bps = 1'000'000'000;  // 1 Gbit/s: timing active, frames ~0.1 us
  }
  cfg.wait_mode = InMemoryWaitMode::kRealTimePoll;
  InMemoryBus bus(clock, cfg);
  std::vector<InMemoryEndpoint*> tx;
  for (int s = 0; s < senders; ++s) {
    InMemoryEndpointConfig c;
    c.name = "tx" + std::to_string(s);
    c.filters = {CanFilter{0x7FF, 0x7FF, false}};  // senders receive nothing
    tx.push_back(&bus.add_endpoint(c));
  }
  InMemoryEndpointConfig rc;
  rc.name = "rx";
  rc.rx_capacity = capacity;
  InMemoryEndpoint& rx = bus.add_endpoint(rc);

  std::atomic<int> done{0};
  StressResult result;
  result.last_seq.assign(static_cast<std::size_t>(senders), 0);
  std::vector<bool> seen_any(static_cast<std::size_t>(senders), false);
  std::thread consumer([&] {
    CanFrame f;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire) == senders;
      bool any = false;
      while (rx.receive(f)) {
        any = true;
        const auto s = static_cast<std::size_t>(f.id - 0x100);
        std::uint32_t seq = 0;
        (void)can_get_le(f, 0, seq);
        if (seen_any[s] && seq <= result.last_seq[s]) {
          ++result.out_of_order;
        }
        seen_any[s] = true;
        result.last_seq[s] = seq;
        ++result.received;
      }
      if (finished && !any) {
        break;
      }
      (void)rx.wait_readable(std::chrono::microseconds(100));
    }
  });
  std::vector<std::thread> producers;
  for (int s = 0; s < senders; ++s) {
    producers.emplace_back([&, s] {
      for (std::uint32_t i = 1; i <= per_sender; ++i) {
        CanFrame f{};
        f.id = 0x100 + static_cast<std::uint32_t>(s);
        f.len = 8;
        (void)can_put_le(f, 0, i);
        while (tx[static_cast<std::size_t>(s)]->send(f) != SendStatus::kOk) {
        }
      }
      done.fetch_add(1, std::memory_order_release);
    });
  }
  for (auto& p : producers) {
    p.join();
  }
  consumer.join();
  // Timed frames may still be on the wire after the consumer saw `done`: drain them.
  CanFrame f;
  while (rx.wait_readable(std::chrono::milliseconds(1)) && rx.receive(f)) {
    ++result.received;
  }
  result.dropped = rx.counters().dropped;
  return result;
}

TEST(InMemoryBusThreads, ManyProducersNoLossNoReordering) {
  constexpr int kSenders = 3;
  constexpr std::uint32_t kPerSender = 20'000;
  for (const bool timed : {false, true}) {
    // Capacity above the total: no frame may be lost whatever the scheduling.
    const StressResult r = stress(kSenders, kPerSender, 1U << 16, timed);
    EXPECT_EQ(r.dropped, 0U) << "timed=" << timed;
    EXPECT_EQ(r.received, kSenders * kPerSender) << "timed=" << timed;
    EXPECT_EQ(r.out_of_order, 0U) << "timed=" << timed;
    for (const std::uint32_t last : r.last_seq) {
      EXPECT_EQ(last, kPerSender);
    }
  }
}

TEST(InMemoryBusThreads, SmallQueueCountsEveryDrop) {
  constexpr int kSenders = 3;
  constexpr std::uint32_t kPerSender = 20'000;
  const StressResult r = stress(kSenders, kPerSender, 16, false);
  EXPECT_EQ(r.received + r.dropped, kSenders * kPerSender) << "every frame received or counted";
  EXPECT_EQ(r.out_of_order, 0U);
}

}  // namespace
}  // namespace teleop::hal
