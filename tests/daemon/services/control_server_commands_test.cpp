// A command means what it said when it said it (issue 25): a command the loop took is waited for
// and answered with its real outcome (a fault-reset for seconds); one it dropped is reported as
// dropped; one that waited too long is never applied; the journal names the client of each.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "control_test_support.hpp"
#include "fake_loop.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;
using test::ask;
using test::ControlClient;
using Clock = std::chrono::steady_clock;

std::string me() {
  return "pid " + std::to_string(::getpid()) + " uid 0 (root)";
}

TEST(ControlServerCommands, ATakenFaultResetIsAnsweredWithItsOutcomeAfterSeconds) {
  FakeLoop loop;
  loop.set_reset_delay(std::chrono::milliseconds(1200));  // the drive services run
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(100);
  cfg.reset_timeout = std::chrono::milliseconds(5000);
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  loop.set_state(DaemonState::kFault);
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ControlClient c(cfg.socket_path);
  const auto t0 = Clock::now();
  const json r = ask(c, R"({"cmd":"fault-reset"})", 6000);
  const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  // The old server replied "did not acknowledge within 100 ms" while the reset ran on.
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["result"], "ok");
  EXPECT_EQ(r["state"], "ready");
  EXPECT_GE(waited_ms, 1100.0);
  EXPECT_NE(journal.wait_for("control: fault-reset from " + me() + ": ok, state ready"), "");
}

TEST(ControlServerCommands, ATakenCommandWithoutOutcomeIsNeverCalledFailed) {
  FakeLoop loop(FakeLoop::Mode::kTakeSilently);
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(100);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  ControlClient c(cfg.socket_path);
  const json r = ask(c, R"({"cmd":"engage"})");
  EXPECT_EQ(r["ok"], false);
  const std::string error = r["error"];
  EXPECT_NE(error.find("the control loop took 'engage' but reported no outcome within 100 ms"),
            std::string::npos)
      << error;
  EXPECT_EQ(error.find("not applied"), std::string::npos) << error;
  EXPECT_EQ(loop.received(), 1);
}

TEST(ControlServerCommands, ACommandTheLoopDroppedOnARestartIsReportedAsDropped) {
  FakeLoop loop(FakeLoop::Mode::kIgnore);
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(2000);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  ControlClient c(cfg.socket_path);
  c.send_raw(R"({"cmd":"engage","id":5})"
             "\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  loop.set_state(DaemonState::kEnabling);
  loop.set_accepting(false);  // the loop restarts: what is queued is dropped
  const json r = json::parse(c.read_line(1000).value());
  EXPECT_EQ(r["id"], 5);
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"], "'engage' dropped unapplied: the loop restarted (state enabling)");
  loop.set_mode(FakeLoop::Mode::kAck);
  loop.set_accepting(true);
  loop.set_state(DaemonState::kReady);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(loop.received(), 0);  // never applied after ready
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["status"]["state"], "ready");
  EXPECT_EQ(server.stats().dropped, 1U);
}

TEST(ControlServerCommands, ACommandThatWaitedBehindAResetTooLongIsNeverSent) {
  FakeLoop loop;
  loop.set_reset_delay(std::chrono::milliseconds(600));
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(200);
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  ControlClient resetting(cfg.socket_path);
  ControlClient other(cfg.socket_path);
  resetting.send_raw(R"({"cmd":"fault-reset"})"
                     "\n");
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const json r = ask(other, R"({"cmd":"engage"})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"],
            "'engage' not applied: it waited 200 ms behind other commands and was "
            "never sent to the loop");
  EXPECT_EQ(json::parse(resetting.read_line(2000).value())["ok"], true);
  EXPECT_EQ(loop.received(), 1);  // the reset only
  EXPECT_EQ(loop.last_command().type, CommandType::kFaultReset);
  EXPECT_NE(journal.wait_for("control: engage from " + me() + ": 'engage' not applied"), "");
}

TEST(ControlServerCommands, TheJournalNamesTheClientOfEveryCommandAndItsOutcome) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  ControlClient c(cfg.socket_path);
  EXPECT_EQ(ask(c, R"({"cmd":"engage"})")["ok"], true);
  EXPECT_EQ(ask(c, R"({"cmd":"engage"})")["ok"], false);
  EXPECT_EQ(ask(c, R"({"cmd":"disengage"})")["ok"], true);
  EXPECT_EQ(ask(c, R"({"cmd":"set-scale","k":2})")["ok"], true);
  EXPECT_EQ(ask(c, R"({"cmd":"fixture-clear"})")["ok"], true);
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  EXPECT_NE(journal.wait_for("control: engage from " + me() + ": ok, state following"), "");
  EXPECT_NE(journal.wait_for("control: engage from " + me() +
                             ": rejected: engage needs state ready (state following)"),
            "");
  EXPECT_NE(journal.wait_for("control: disengage from " + me() + ": ok, state ready"), "");
  EXPECT_NE(journal.wait_for("control: set-scale from " + me() + ": ok"), "");
  EXPECT_NE(journal.wait_for("control: fixture-clear from " + me() + ": ok"), "");
  for (const std::string& line : journal.lines()) {
    EXPECT_EQ(line.find("status"), std::string::npos) << "reading is not journalled: " << line;
  }
}

}  // namespace
}  // namespace teleop::daemon
