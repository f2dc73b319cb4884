// SystemdNotifier and WatchdogSupervisor against a real NOTIFY_SOCKET.
#include "teleop/daemon/services/systemd_notifier.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "notify_socket.hpp"
#include "teleop/daemon/services/systemd_watchdog.hpp"

namespace teleop::daemon {
namespace {

using namespace std::chrono_literals;

void set_watchdog_env(const std::string& usec, pid_t pid) {
  ::setenv("WATCHDOG_USEC", usec.c_str(), 1);
  ::setenv("WATCHDOG_PID", std::to_string(pid).c_str(), 1);
}
void clear_watchdog_env() {
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
}

TEST(SystemdNotifier, OutsideSystemdEverythingIsANoOp) {
  ::unsetenv("NOTIFY_SOCKET");
  clear_watchdog_env();
  const SystemdNotifier n;
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.watchdog_interval().has_value());
  EXPECT_FALSE(n.ready("x"));
  EXPECT_FALSE(n.watchdog());
  EXPECT_TRUE(n.last_error().empty());
}

TEST(SystemdNotifier, SendsReadyStatusStoppingWatchdog) {
  const test::NotifySocket sock;
  set_watchdog_env("200000", ::getpid());
  const SystemdNotifier n;
  EXPECT_TRUE(n.enabled());
  ASSERT_TRUE(n.watchdog_interval().has_value());
  EXPECT_EQ(n.watchdog_interval()->count(), 200000);
  EXPECT_TRUE(n.ready("ready: 6 drives enabled"));
  EXPECT_EQ(sock.receive(), "READY=1\nSTATUS=ready: 6 drives enabled");
  EXPECT_TRUE(n.status("following, k=1"));
  EXPECT_EQ(sock.receive(), "STATUS=following, k=1");
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(sock.receive(), "WATCHDOG=1");
  EXPECT_TRUE(n.stopping("stopping: disabling drives"));
  EXPECT_EQ(sock.receive(), "STOPPING=1\nSTATUS=stopping: disabling drives");
  clear_watchdog_env();
}

TEST(SystemdNotifier, WatchdogForAnotherPidIsNotOurs) {
  const test::NotifySocket sock;
  set_watchdog_env("200000", ::getpid() + 1);
  const SystemdNotifier n;
  EXPECT_FALSE(n.watchdog_interval().has_value());
  clear_watchdog_env();
}

TEST(SystemdNotifier, ReportsSendFailure) {
  ::setenv("NOTIFY_SOCKET", "/nonexistent/teleop-notify", 1);
  const SystemdNotifier n;
  EXPECT_FALSE(n.ready());
  EXPECT_NE(n.last_error().find("sd_notify"), std::string::npos);
  ::unsetenv("NOTIFY_SOCKET");
}

TEST(WatchdogSupervisor, PetsOnlyWhenTheCounterAdvanced) {
  const test::NotifySocket sock;
  set_watchdog_env("100000", ::getpid());
  const SystemdNotifier n;
  std::atomic<std::uint64_t> cycles{0};
  std::string status = "ready";
  WatchdogSupervisor sup(n, cycles, [&] { return status; });
  EXPECT_EQ(sup.check_period().count(), 50);  // half of WatchdogSec=100 ms
  sup.check_once();                           // first look: records, no pet; status sent
  EXPECT_EQ(sock.receive(100), "STATUS=ready");
  EXPECT_EQ(sock.receive(50), std::nullopt);
  cycles.fetch_add(37);
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  sup.check_once();  // no progress: no pet
  sup.check_once();
  EXPECT_EQ(sock.receive(50), std::nullopt);
  status = "following";
  cycles.fetch_add(1);
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  EXPECT_EQ(sock.receive(100), "STATUS=following");
  const WatchdogStats st = sup.stats();
  EXPECT_EQ(st.checks, 5U);
  EXPECT_EQ(st.pets, 2U);
  EXPECT_EQ(st.stalls, 2U);
  EXPECT_EQ(st.status_updates, 2U);
  clear_watchdog_env();
}

TEST(WatchdogSupervisor, ThreadStopsPettingWhenTheLoopFreezes) {
  const test::NotifySocket sock;
  set_watchdog_env("20000", ::getpid());  // 20 ms → checks every 10 ms
  const SystemdNotifier n;
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<bool> frozen{false};
  std::atomic<bool> done{false};
  std::thread loop([&] {
    while (!done) {
      if (!frozen) {
        cycles.fetch_add(1);
      }
      std::this_thread::sleep_for(1ms);
    }
  });
  // systemd reads the notify socket promptly; so does this reader (the datagram queue is short).
  std::atomic<std::uint64_t> received{0};
  std::thread reader([&] {
    while (!done) {
      if (auto m = sock.receive(20); m && *m == "WATCHDOG=1") {
        received.fetch_add(1);
      }
    }
  });
  WatchdogSupervisor sup(n, cycles);
  sup.start();
  std::this_thread::sleep_for(200ms);
  const std::uint64_t pets_before_freeze = received.load();
  frozen = true;
  std::this_thread::sleep_for(50ms);  // let an in-flight check pass
  const std::uint64_t pets_at_freeze = received.load();
  std::this_thread::sleep_for(300ms);
  const std::uint64_t pets_after = received.load();
  frozen = false;
  std::this_thread::sleep_for(100ms);
  const std::uint64_t pets_resumed = received.load();
  sup.stop();
  done = true;
  loop.join();
  reader.join();
  EXPECT_GE(pets_before_freeze, 5U);  // ~20 checks in 200 ms, most of them pets
  EXPECT_EQ(pets_after, pets_at_freeze) << "petted while the loop was frozen";
  EXPECT_GT(sup.stats().stalls, 10U);  // ~30 stalled checks in 300 ms
  EXPECT_GT(pets_resumed, pets_after);
  EXPECT_EQ(sup.stats().pets, pets_resumed);
  clear_watchdog_env();
}

}  // namespace
}  // namespace teleop::daemon
