// HIL (inside user-mode Linux): the in-memory bus and SocketCAN on vcan0 have the same semantics.
// One scenario (standard/extended/RTR/FD frames, filters, an FD and a classical listener) runs on
// both; what every endpoint receives must be identical.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal {
namespace {

using std::chrono_literals::operator""ms;

/// What an endpoint saw, without timestamps.
struct Seen {
  std::uint32_t id;
  bool extended;
  bool rtr;
  bool fd;
  bool brs;
  std::uint8_t len;
  std::vector<std::uint8_t> data;
  bool operator==(const Seen&) const = default;
};

std::vector<CanFilter> listener_filters() {
  // 0x100..0x17F standard, plus extended 0x1234500..0x12345FF.
  return {CanFilter{0x100, 0x780, false}, CanFilter{0x1234500, 0x1FFFFF00, true}};
}

std::vector<CanFrame> scenario() {
  std::vector<CanFrame> frames;
  frames.push_back(make_can_frame(0x100, {1}));
  frames.push_back(make_can_frame(0x17F, {1, 2, 3, 4, 5, 6, 7, 8}));
  frames.push_back(make_can_frame(0x180, {9}));                            // filtered out
  frames.push_back(make_can_frame(0x1234567, {0xAA, 0xBB}, false, true));  // extended, passes
  frames.push_back(make_can_frame(0x1234667, {0xCC}, false, true));        // extended, filtered
  frames.push_back(make_can_frame(0x101, {}, false, true));                // extended 0x101: format
  CanFrame rtr = make_can_frame(0x120, {});
  rtr.rtr = true;
  rtr.len = 2;
  frames.push_back(rtr);
  CanFrame fd = make_can_frame(0x130, {});
  fd.fd = true;
  fd.brs = true;
  fd.len = 32;
  for (std::uint8_t i = 0; i < 32; ++i) {
    fd.data[i] = static_cast<std::uint8_t>(0xF0 ^ i);
  }
  frames.push_back(fd);
  CanFrame fd_nobrs = fd;
  fd_nobrs.id = 0x131;
  fd_nobrs.brs = false;
  fd_nobrs.len = 12;
  frames.push_back(fd_nobrs);
  return frames;
}

std::vector<Seen> drain(CanChannel& ch) {
  std::vector<Seen> seen;
  CanFrame f;
  for (;;) {
    while (ch.receive(f)) {
      seen.push_back(
          Seen{f.id, f.extended, f.rtr, f.fd, f.brs, f.len,
               std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + (f.rtr ? 0 : f.len))});
    }
    if (!ch.wait_readable(200ms)) {
      return seen;
    }
  }
}

struct Observations {
  std::vector<SendStatus> sender_status;
  std::vector<SendStatus> classic_fd_status;
  std::vector<Seen> sender;
  std::vector<Seen> fd_listener;
  std::vector<Seen> classic_listener;
};

Observations run(CanChannel& sender, CanChannel& fd_listener, CanChannel& classic_listener) {
  Observations o;
  for (const CanFrame& f : scenario()) {
    o.sender_status.push_back(sender.send(f));
  }
  CanFrame fd = make_can_frame(0x140, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  o.classic_fd_status.push_back(classic_listener.send(fd));
  o.classic_fd_status.push_back(classic_listener.send(make_can_frame(0x150, {7})));
  o.sender = drain(sender);
  o.fd_listener = drain(fd_listener);
  o.classic_listener = drain(classic_listener);
  return o;
}

TEST(CanConformance, InMemoryBusBehavesLikeSocketCan) {
  const char* in_uml = std::getenv("TELEOP_IN_UML");
  ASSERT_TRUE(in_uml != nullptr && std::string(in_uml) == "1")
      << "needs kernel CAN: run through tests/hil/uml-run (ctest -L hil)";

  SocketCanConfig sc;
  sc.interface = "vcan0";
  sc.fd = CanFdMode::kRequired;
  SocketCanChannel s_sender(sc);
  sc.filters = listener_filters();
  SocketCanChannel s_fd(sc);
  sc.fd = CanFdMode::kOff;
  SocketCanChannel s_classic(sc);
  const Observations kernel = run(s_sender, s_fd, s_classic);

  MonotonicClock clock;
  InMemoryBusConfig bc;
  bc.wait_mode = InMemoryWaitMode::kRealTimePoll;
  InMemoryBus bus(clock, bc);
  InMemoryEndpointConfig ec;
  ec.fd = true;
  InMemoryEndpoint& m_sender = bus.add_endpoint(ec);
  ec.filters = listener_filters();
  InMemoryEndpoint& m_fd = bus.add_endpoint(ec);
  ec.fd = false;
  InMemoryEndpoint& m_classic = bus.add_endpoint(ec);
  const Observations memory = run(m_sender, m_fd, m_classic);

  // Sanity of the scenario itself (so that equality is not trivially empty == empty).
  ASSERT_EQ(kernel.fd_listener.size(), 7U);  // 6 from the sender, 0x150 from the classical one
  ASSERT_EQ(kernel.classic_listener.size(), 4U);
  ASSERT_EQ(kernel.sender.size(), 1U) << "the sender sees 0x150 only, never its own frames";
  EXPECT_EQ(kernel.sender[0].id, 0x150U);
  EXPECT_EQ(kernel.classic_fd_status[0], SendStatus::kInvalid) << "FD on a classical channel";

  EXPECT_EQ(memory.sender_status, kernel.sender_status);
  EXPECT_EQ(memory.classic_fd_status, kernel.classic_fd_status);
  EXPECT_TRUE(memory.sender == kernel.sender);
  ASSERT_EQ(memory.fd_listener.size(), kernel.fd_listener.size());
  for (std::size_t i = 0; i < kernel.fd_listener.size(); ++i) {
    EXPECT_TRUE(memory.fd_listener[i] == kernel.fd_listener[i])
        << "FD listener frame " << i << ": id " << std::hex << memory.fd_listener[i].id << " vs "
        << kernel.fd_listener[i].id;
  }
  ASSERT_EQ(memory.classic_listener.size(), kernel.classic_listener.size());
  for (std::size_t i = 0; i < kernel.classic_listener.size(); ++i) {
    EXPECT_TRUE(memory.classic_listener[i] == kernel.classic_listener[i])
        << "classical listener frame " << i << ": id " << std::hex << memory.classic_listener[i].id
        << " vs " << kernel.classic_listener[i].id;
  }
}

/// What a batch scenario observed: send counts and statuses, receive batch sizes, received ids.
struct BatchObservations {
  std::size_t first_sent{0};
  SendStatus first_status{SendStatus::kOk};
  std::size_t rest_sent{0};
  SendStatus rest_status{SendStatus::kOk};
  std::vector<std::size_t> batch_sizes;
  std::vector<std::uint32_t> ids;
  std::uint64_t sent_counter{0};
  std::uint64_t received_counter{0};
};

/// 70 classical frames in one send_batch (more than SocketCanChannel::kBatchFrames, so it takes
/// several sendmmsg calls) with an FD frame at index 50 that the classical sender must refuse;
/// then the rest; the listener takes them in batches of 16.
BatchObservations run_batches(CanChannel& sender, CanChannel& listener) {
  std::vector<CanFrame> frames;
  for (std::uint32_t i = 0; i < 70; ++i) {
    CanFrame f = make_can_frame(0x200 + i, {});
    f.len = static_cast<std::uint8_t>(i % 9);
    for (std::uint8_t b = 0; b < f.len; ++b) {
      f.data[b] = static_cast<std::uint8_t>(i);
    }
    frames.push_back(f);
  }
  frames[50].fd = true;
  BatchObservations o;
  o.first_sent = sender.send_batch(frames, o.first_status);
  o.rest_sent = sender.send_batch(std::span<const CanFrame>(frames).subspan(51), o.rest_status);
  std::this_thread::sleep_for(100ms);  // every frame has arrived (69 x ~0.1 ms at 1 Mbit/s)
  std::vector<CanFrame> batch(16);
  for (;;) {
    const std::size_t n = listener.receive_batch(batch);
    o.batch_sizes.push_back(n);
    for (std::size_t i = 0; i < n; ++i) {
      o.ids.push_back(batch[i].id);
      EXPECT_EQ(batch[i].len, (batch[i].id - 0x200) % 9) << "frame " << std::hex << batch[i].id;
      EXPECT_NE(batch[i].timestamp_ns, 0) << "every received frame is stamped";
    }
    if (n < batch.size()) {
      break;
    }
  }
  o.sent_counter = sender.counters().sent;
  o.received_counter = listener.counters().received;
  return o;
}

TEST(CanConformance, BatchesBehaveLikeSingleFramesOnBothBuses) {
  const char* in_uml = std::getenv("TELEOP_IN_UML");
  ASSERT_TRUE(in_uml != nullptr && std::string(in_uml) == "1")
      << "needs kernel CAN: run through tests/hil/uml-run (ctest -L hil)";
  SocketCanConfig sc;
  sc.interface = "vcan1";
  SocketCanChannel s_sender(sc);
  SocketCanChannel s_listener(sc);
  const BatchObservations kernel = run_batches(s_sender, s_listener);

  MonotonicClock clock;
  InMemoryBusConfig bc;
  bc.wait_mode = InMemoryWaitMode::kRealTimePoll;
  InMemoryBus bus(clock, bc);
  InMemoryEndpoint& m_sender = bus.add_endpoint(InMemoryEndpointConfig{});
  InMemoryEndpoint& m_listener = bus.add_endpoint(InMemoryEndpointConfig{});
  const BatchObservations memory = run_batches(m_sender, m_listener);

  for (const BatchObservations* o : {&kernel, &memory}) {
    const char* which = o == &kernel ? "SocketCAN" : "in-memory";
    EXPECT_EQ(o->first_sent, 50U) << which << ": the batch stops before the invalid frame";
    EXPECT_EQ(o->first_status, SendStatus::kInvalid) << which;
    EXPECT_EQ(o->rest_sent, 19U) << which;
    EXPECT_EQ(o->rest_status, SendStatus::kOk) << which;
    EXPECT_EQ(o->batch_sizes, (std::vector<std::size_t>{16, 16, 16, 16, 5})) << which;
    ASSERT_EQ(o->ids.size(), 69U) << which;
    for (std::size_t i = 0; i < o->ids.size(); ++i) {
      EXPECT_EQ(o->ids[i], 0x200U + (i < 50 ? i : i + 1)) << which << ": order kept at " << i;
    }
    EXPECT_EQ(o->sent_counter, 69U) << which;
    EXPECT_EQ(o->received_counter, 69U) << which;
  }
}

}  // namespace
}  // namespace teleop::hal
