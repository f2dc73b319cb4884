// The stop always gets through (issue 25): disengage takes the stop lane and is answered when the
// loop has acted on it, whatever other clients do (idle connections filling the table, slow-loris
// partial lines, a status flood, a pending command on the same connection); idle clients time
// out; per-peer limits; a half-closed client is answered and closed without a busy loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "control_test_support.hpp"
#include "fake_loop.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;
using test::ask;
using test::ControlClient;
using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

class StopUnderLoad : public ::testing::TestWithParam<int> {};

TEST_P(StopUnderLoad, DisengageIsAnsweredWithinMillisecondsOfTheLoopActing) {
  const int idle_clients = GetParam();
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();  // the defaults: 16 clients, 8 per peer
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  // Idle connections that never send a byte (the old server refused the 17th: "too many
  // clients"), slow-loris clients trickling a line that never ends, a status flood.
  std::vector<std::unique_ptr<ControlClient>> idle;
  for (int i = 0; i < idle_clients; ++i) {
    idle.push_back(std::make_unique<ControlClient>(cfg.socket_path));
  }
  std::atomic<bool> done{false};
  std::thread loris([&] {
    std::vector<std::unique_ptr<ControlClient>> slow;
    for (int i = 0; i < 4; ++i) {
      slow.push_back(std::make_unique<ControlClient>(cfg.socket_path));
    }
    const std::string partial = R"({"cmd":"status","id":"loris)";
    for (std::size_t i = 0; !done.load(); ++i) {
      for (auto& s : slow) {
        s->send_raw(std::string(1, partial[i % partial.size()]));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::atomic<int> flood_replies{0};
  std::thread flood([&] {
    auto f = std::make_unique<ControlClient>(cfg.socket_path);
    while (!done.load()) {
      f->send_raw(std::string(8, ' ') + R"({"cmd":"status"})" + "\n");
      if (f->read_line(1000)) {
        flood_replies.fetch_add(1);
      } else {
        f = std::make_unique<ControlClient>(cfg.socket_path);  // evicted: come back
      }
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::vector<double> latency_ms;
  for (int trial = 0; trial < 20; ++trial) {
    loop.set_state(DaemonState::kFollowing);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ControlClient op(cfg.socket_path);
    const json r = ask(op, R"({"cmd":"disengage","id":"stop"})");
    const auto answered = Clock::now();
    ASSERT_EQ(r.value("ok", false), true) << r.dump();
    EXPECT_EQ(r["id"], "stop");
    EXPECT_EQ(r["state"], "ready");
    latency_ms.push_back(ms_between(loop.last_stop_at(), answered));
  }
  done = true;
  loris.join();
  flood.join();
  std::sort(latency_ms.begin(), latency_ms.end());
  const double median = latency_ms[latency_ms.size() / 2];
  std::printf(
      "disengage with %d idle clients, 4 slow-loris, a status flood (%d replies): "
      "reply after the loop acted: median %.2f ms, max %.2f ms (20 trials)\n",
      idle_clients, flood_replies.load(), median, latency_ms.back());
  // The figure is measured and printed, not asserted as a time (2 noisy shared cores, and this
  // test also runs under the sanitizers): the bound only catches a disengage that waited behind
  // another command, a reply or an ack timeout (>= 1000 ms). The structural guarantees are
  // asserted below and in ADisengageBehindAPendingCommand...
  EXPECT_LT(median, 250.0);
  EXPECT_EQ(loop.stops_acted(), 20U);
  EXPECT_EQ(server.stats().rejected_clients, 0U);
  EXPECT_GT(server.stats().evicted, 0U);
  EXPECT_NE(journal.wait_for("control: disengage from pid " + std::to_string(::getpid())), "");
  EXPECT_NE(journal.wait_for("control: evicted the connection of pid "), "");
}

INSTANTIATE_TEST_SUITE_P(IdleClients, StopUnderLoad, ::testing::Values(16, 64));

TEST(ControlServerStop, ADisengageBehindAPendingCommandActsAtOnceAndIsAnsweredInOrder) {
  FakeLoop loop(FakeLoop::Mode::kIgnore);  // the engage is never taken
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(400);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  loop.set_state(DaemonState::kFollowing);
  ControlClient c(cfg.socket_path);
  c.send_raw("{\"cmd\":\"set-scale\",\"k\":2,\"id\":1}\n{\"cmd\":\"disengage\",\"id\":2}\n");
  const auto sent = Clock::now();
  while (loop.stops_acted() == 0 && ms_between(sent, Clock::now()) < 300) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(loop.stops_acted(), 1U) << "the stop waited behind the pending set-scale";
  EXPECT_LT(ms_between(sent, loop.last_stop_at()), 300.0);
  const json a = json::parse(c.read_line().value());
  const json b = json::parse(c.read_line().value());
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["ok"], false);
  EXPECT_NE(a["error"].get<std::string>().find("not applied"), std::string::npos) << a.dump();
  EXPECT_EQ(b["id"], 2);
  EXPECT_EQ(b["ok"], true) << b.dump();
  EXPECT_EQ(b["state"], "ready");
  EXPECT_EQ(loop.received(), 0);
}

TEST(ControlServerStop, WhileTheLoopTakesNoCommandsDisengageIsOkAndCommandsAreRefused) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  loop.set_accepting(false);
  loop.set_state(DaemonState::kEnabling);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ControlClient c(cfg.socket_path);
  const auto t0 = Clock::now();
  json r = ask(c, R"({"cmd":"engage"})");
  EXPECT_LT(ms_between(t0, Clock::now()), 500.0);  // at once, not after the ack timeout
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"],
            "the loop does not take commands during enabling; nothing was queued, try again");
  r = ask(c, R"({"cmd":"disengage"})");
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["message"], "not following (state enabling)");
  // Nothing crosses the start-up: once the loop takes commands, none of those is applied.
  loop.set_accepting(true);
  loop.set_state(DaemonState::kReady);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(loop.received(), 0);
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["status"]["state"], "ready");
  EXPECT_NE(journal.wait_for("control: engage from pid " + std::to_string(::getpid()) +
                             " uid 0 (root): refused: the loop does not take commands during "
                             "enabling"),
            "");
}

TEST(ControlServerStop, IdleAndSlowLorisClientsAreClosedWithAJournalLine) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.idle_timeout = std::chrono::milliseconds(150);
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  ControlClient silent(cfg.socket_path);
  ControlClient loris(cfg.socket_path);
  const auto t0 = Clock::now();
  std::optional<std::string> r;
  for (int i = 0; i < 50 && !(r = loris.read_line(10)); ++i) {
    loris.send_raw("{");  // bytes, never a complete request
  }
  ASSERT_TRUE(r.has_value());
  EXPECT_GE(ms_between(t0, Clock::now()), 140.0);
  EXPECT_NE(r->find("connection closed: no complete request for 150 ms "
                    "(control_socket.idle_timeout_ms)"),
            std::string::npos)
      << *r;
  const auto s = silent.read_line(1000);
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(silent.read_line(200).has_value());  // closed
  EXPECT_EQ(server.stats().idle_closed, 2U);
  EXPECT_NE(journal.wait_for("control: closed the connection of pid " + std::to_string(::getpid()) +
                             " uid 0 (root): no complete request"),
            "");
  // A client that keeps asking is not idle.
  ControlClient busy(cfg.socket_path);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(ask(busy, R"({"cmd":"status"})")["ok"], true);
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
  }
}

TEST(ControlServerStop, APeerOverItsLimitEvictsItsOwnLongestIdleConnection) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.max_clients_per_peer = 2;
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  ControlClient a(cfg.socket_path);
  EXPECT_EQ(ask(a, R"({"cmd":"status"})")["ok"], true);
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ControlClient b(cfg.socket_path);
  EXPECT_EQ(ask(b, R"({"cmd":"status"})")["ok"], true);
  ControlClient c(cfg.socket_path);
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  const auto evicted = a.read_line(1000);
  ASSERT_TRUE(evicted.has_value());
  EXPECT_NE(evicted->find("uid 0 holds more than 2 connections "
                          "(control_socket.max_clients_per_peer)"),
            std::string::npos)
      << *evicted;
  EXPECT_EQ(ask(b, R"({"cmd":"status"})")["ok"], true);
  EXPECT_EQ(server.stats().evicted, 1U);
  EXPECT_NE(journal.wait_for("control: evicted the connection of pid "), "");
}

TEST(ControlServerStop, AHalfClosedClientIsAnsweredThenClosedWithoutSpinning) {
  FakeLoop loop(FakeLoop::Mode::kIgnore);
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(400);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  ControlClient c(cfg.socket_path);
  c.send_raw("{\"cmd\":\"engage\",\"id\":1}\n{\"cmd\":\"status\",\"id\":2}\n{\"cmd\":\"sta");
  c.shutdown_write();  // EOF with replies pending (and a partial line, no request)
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::uint64_t before = server.stats().poll_iterations;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::uint64_t wakeups = server.stats().poll_iterations - before;
  // 1 ms polls while the engage waits: about 200; polling the EOF spun ~10^5 times.
  std::printf("poll wake-ups in 200 ms with a half-closed client pending: %llu\n",
              static_cast<unsigned long long>(wakeups));
  EXPECT_LT(wakeups, 600U);
  const json a = json::parse(c.read_line(2000).value());
  const json b = json::parse(c.read_line(2000).value());
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["ok"], false);
  EXPECT_EQ(b["id"], 2);
  EXPECT_EQ(b["ok"], true);
  EXPECT_FALSE(c.read_line(500).has_value());  // then closed
  const std::uint64_t idle_before = server.stats().poll_iterations;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LT(server.stats().poll_iterations - idle_before, 10U);  // idle: 200 ms polls
}

}  // namespace
}  // namespace teleop::daemon
