// ControlServer against a fake loop end: round trips, acknowledgements, bad requests, many
// clients, socket permissions.
#include "teleop/daemon/services/control_server.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "control_client.hpp"
#include "fake_loop.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string socket_path() {
  return (fs::temp_directory_path() /
          ("teleop-ctl-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".sock"))
      .string();
}

json ask(test::ControlClient& c, const std::string& line) {
  const auto r = c.request(line);
  EXPECT_TRUE(r.has_value()) << "no reply to " << line;
  return r ? json::parse(*r) : json{};
}

TEST(ControlServer, StatusRoundTripAndSocketMode) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, [] {
    return json{{"log", {{"dropped", 0}}}};
  });
  server.start();
  struct stat st {};
  ASSERT_EQ(::stat(cfg.socket_path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777U, 0660U);
  test::ControlClient c(cfg.socket_path);
  const auto raw = c.request(R"({"cmd":"status","id":7})");
  ASSERT_TRUE(raw.has_value());
  const json r = json::parse(*raw);
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["id"], 7);
  ASSERT_TRUE(r.contains("status")) << r.dump();
  const json& s = r["status"];
  EXPECT_EQ(s["state"], "ready");
  EXPECT_EQ(s["loop"]["overruns"], 2);
  EXPECT_GE(s["loop"]["cycles"].get<int>(), 1234);
  EXPECT_DOUBLE_EQ(s["loop"]["compute"]["p99_us"].get<double>(), 80.5);
  EXPECT_DOUBLE_EQ(s["tracking_error"]["rms_m"].get<double>(), 1.5e-4);
  EXPECT_DOUBLE_EQ(s["tracking_error"]["hand"]["measured_rms_m"].get<double>(), 2.5e-4);
  ASSERT_EQ(s["drives"].size(), 6U);
  EXPECT_EQ(s["drives"][5]["node_id"], 6);
  EXPECT_EQ(s["drives"][5]["bus"], 1);
  EXPECT_EQ(s["drives"][5]["state"], "operation enabled");
  EXPECT_DOUBLE_EQ(s["drives"][5]["position"].get<double>(), 0.5);
  ASSERT_EQ(s["buses"].size(), 2U);
  EXPECT_EQ(s["buses"][0]["name"], "can0");
  EXPECT_DOUBLE_EQ(s["buses"][0]["load_percent"].get<double>(), 52.5);
  EXPECT_EQ(r["recording"]["available"], false);
  EXPECT_EQ(r["log"]["dropped"], 0);
  server.stop();
  EXPECT_FALSE(fs::exists(cfg.socket_path));
}

TEST(ControlServer, CommandsReachTheLoopAndCarryItsAnswer) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  test::ControlClient c(cfg.socket_path);
  json r = ask(c, R"({"cmd":"engage"})");
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["result"], "ok");
  EXPECT_EQ(r["state"], "following");
  r = ask(c, R"({"cmd":"engage"})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["result"], "rejected");
  EXPECT_EQ(r["error"], "engage needs state ready");
  r = ask(c, R"({"cmd":"set-scale","k":2.5})");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(loop.last_value(), 2.5);
  // Pipelined requests on one connection are answered in order.
  c.send_raw("{\"cmd\":\"disengage\",\"id\":1}\n{\"cmd\":\"status\",\"id\":2}\n");
  const json a = json::parse(c.read_line().value());
  const json b = json::parse(c.read_line().value());
  EXPECT_EQ(a["id"], 1);
  EXPECT_EQ(a["state"], "ready");
  EXPECT_EQ(b["id"], 2);
  EXPECT_EQ(b["status"]["state"], "ready");
  EXPECT_EQ(b["status"]["scale_k"], json::array({2.5, 2.5, 2.5}));  // set-scale: uniform
  // The disengage took the stop lane, not the command queue.
  EXPECT_EQ(loop.received(), 3);
  EXPECT_EQ(server.stats().commands_sent, 3U);
  EXPECT_EQ(server.stats().stops_requested, 1U);
  EXPECT_EQ(loop.stops_acted(), 1U);
}

TEST(ControlServer, BadRequestsGetErrorsAndNeverReachTheLoop) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  cfg.max_request_bytes = 1024;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  test::ControlClient c(cfg.socket_path);
  const std::vector<std::pair<std::string, std::string>> cases{
      {"not json", "malformed JSON"},
      {"[1,2]", "request must be a JSON object"},
      {R"({"command":"status"})", "missing \"cmd\""},
      {R"({"cmd":42})", "\"cmd\" must be a string"},
      {R"({"cmd":"explode"})", "unknown command \"explode\"; allowed: status, engage"},
      {R"({"cmd":"set-scale"})", "missing \"k\""},
      {R"({"cmd":"set-scale","k":"2"})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":-1})", "k = -1 out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":1e9})", "out of range"},
      {R"({"cmd":"record-start"})", "missing \"file\""},
      {R"({"cmd":"record-stop"})", "recording is not available"},
  };
  for (const auto& [request, expected] : cases) {
    const json r = ask(c, request);
    EXPECT_EQ(r["ok"], false) << request;
    EXPECT_NE(r.value("error", "").find(expected), std::string::npos)
        << request << " -> " << r.dump();
  }
  // The connection survives bad requests.
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  // Oversized: error reply, then the server closes that connection.
  test::ControlClient big(cfg.socket_path);
  const auto r = big.request(std::string(5000, 'x'));
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->find("request longer than 1024 bytes"), std::string::npos) << *r;
  EXPECT_FALSE(big.read_line(500).has_value());
  EXPECT_EQ(loop.received(), 0);
  EXPECT_EQ(server.stats().errors, cases.size() + 1);
  // Other clients are unaffected.
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
}

TEST(ControlServer, ALoopThatDoesNotTakeACommandGetsItWithdrawnNeverApplied) {
  FakeLoop loop(FakeLoop::Mode::kIgnore);
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(100);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  test::ControlClient c(cfg.socket_path);
  const json r = ask(c, R"({"cmd":"fault-reset"})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"].get<std::string>(),
            "'fault-reset' not applied: the control loop did not take it within 100 ms (state "
            "ready); it was withdrawn and will never be applied");
  // The loop recovers: the withdrawn command is skipped, never applied.
  loop.set_mode(FakeLoop::Mode::kAck);
  EXPECT_EQ(ask(c, R"({"cmd":"set-scale","k":3})")["ok"], true);
  EXPECT_EQ(loop.received(), 1);
  EXPECT_EQ(loop.last_command().type, CommandType::kSetScale);
  EXPECT_EQ(server.stats().withdrawn, 1U);
}

TEST(ControlServer, ManyClientsConcurrentlyAndAClientLimit) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  cfg.max_clients = 8;
  cfg.max_clients_per_peer = 16;  // all of them are this process: the table limit applies
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      test::ControlClient c(cfg.socket_path);
      for (int i = 0; i < 25; ++i) {
        const std::string req = (i % 5 == 0)
                                    ? R"({"cmd":"set-scale","k":)" + std::to_string(1 + t) + "}"
                                    : R"({"cmd":"status"})";
        const auto r = c.request(req, 5000);
        if (r && json::parse(*r)["ok"] == true) {
          ok.fetch_add(1);
        }
      }
    });
  }
  for (auto& t : threads) {
    t.join();
  }
  EXPECT_EQ(ok.load(), 8 * 25);
  EXPECT_EQ(loop.received(), 8 * 5);
  // A ninth concurrent client gets in: the longest-idle one is evicted, with a message.
  std::vector<std::unique_ptr<test::ControlClient>> held;
  for (int i = 0; i < 8; ++i) {
    held.push_back(std::make_unique<test::ControlClient>(cfg.socket_path));
    ASSERT_TRUE(held.back()->request(R"({"cmd":"status"})").has_value());
  }
  test::ControlClient extra(cfg.socket_path);
  EXPECT_EQ(ask(extra, R"({"cmd":"status"})")["ok"], true);
  const auto r = held.front()->read_line();
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->find("connection closed to make room: more than 8 clients "
                    "(control_socket.max_clients) and this one was the longest idle"),
            std::string::npos)
      << *r;
  EXPECT_FALSE(held.front()->read_line(200).has_value());  // closed
  EXPECT_EQ(server.stats().evicted, 1U);
  EXPECT_EQ(server.stats().rejected_clients, 0U);
}

TEST(ControlServer, RecordStartStopThroughTheSocket) {
  FakeLoop loop;
  const fs::path dir = fs::temp_directory_path() / ("teleop-ctl-rec-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Recorder recorder({dir.string()});
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), &recorder);
  server.start();
  test::ControlClient c(cfg.socket_path);
  json r = ask(c, R"({"cmd":"record-start","file":"a.csv"})");
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["path"], (dir / "a.csv").string());
  EXPECT_TRUE(recorder.active());
  for (int i = 0; i < 100; ++i) {
    TelemetryRecord t;
    t.cycle = static_cast<std::uint64_t>(i);
    EXPECT_TRUE(recorder.push(t));
  }
  r = ask(c, R"({"cmd":"record-start","file":"b.csv"})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("already recording"), std::string::npos);
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["recording"]["active"], true);
  r = ask(c, R"({"cmd":"record-stop"})");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["dropped"], 0);
  EXPECT_FALSE(recorder.active());
  // The reply waits at most 5 ms for the writer (this thread answers a disengage within 10 ms);
  // every row is written once the state says "stopped" (a sanitizer build takes longer).
  json rec = json::object();
  for (int i = 0; i < 500 && rec.value("state", "") != "stopped"; ++i) {
    rec = ask(c, R"({"cmd":"status"})")["recording"];
    if (rec.value("state", "") != "stopped") {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  EXPECT_EQ(rec.value("state", ""), "stopped") << rec.dump();
  EXPECT_EQ(rec["rows_written"], 100) << rec.dump();
  fs::remove_all(dir);
}

TEST(ControlServer, StaleSocketIsReplacedLiveOneIsNot) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  {
    ControlServer first(cfg, loop.commands(), loop.status(), nullptr);
    first.start();
    ControlServer second(cfg, loop.commands(), loop.status(), nullptr);
    try {
      second.start();
      FAIL() << "second server took over a live socket";
    } catch (const ControlServerError& e) {
      EXPECT_NE(std::string(e.what()).find("another process is serving"), std::string::npos);
    }
  }
  // A leftover socket file from a crash (nobody listening) is replaced.
  ControlServer crashed(cfg, loop.commands(), loop.status(), nullptr);
  crashed.start();
  ASSERT_EQ(::link(cfg.socket_path.c_str(), (cfg.socket_path + ".keep").c_str()), 0);
  crashed.stop();
  fs::rename(cfg.socket_path + ".keep", cfg.socket_path);
  ControlServer again(cfg, loop.commands(), loop.status(), nullptr);
  EXPECT_NO_THROW(again.start());
  test::ControlClient c(cfg.socket_path);
  EXPECT_TRUE(c.request(R"({"cmd":"status"})").has_value());
  cfg.socket_path = "/nonexistent-teleop-dir/control.sock";
  ControlServer missing(cfg, loop.commands(), loop.status(), nullptr);
  try {
    missing.start();
    FAIL();
  } catch (const ControlServerError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

TEST(ControlServer, KeepsServingAfterEveryHostileRequest) {
  // Each line once aborted the daemon (an uncaught nlohmann exception) or is a byte/number/type
  // edge: every one gets a valid error reply, and the server answers the next client.
  using namespace std::string_literals;
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  const std::vector<std::string> lines{
      R"({"cmd":"status","id":1e999})",
      R"({"cmd":"set-scale","k":1e400})",
      R"({"cmd":"set-scale","k":-1e400})",
      "1e999",
      R"({"cmd":"set-scale","k":-0})",
      R"({"cmd":"set-scale","k":-0.0})",
      R"({"cmd":"set-scale","k":1e-400})",
      R"({"cmd":"set-scale","k":18446744073709551616})",
      R"({"cmd":"set-scale","k":123456789012345678901234567890123456789})",
      R"({"cmd":"set-scale","k":NaN})",
      R"({"cmd":"set-scale","k":-Infinity})",
      R"({"cmd":"set-scale","k":"NaN"})",
      R"({"cmd":"status","id":true})",
      R"({"cmd":"status","id":[1]})",
      R"({"cmd":"status","id":{"a":1}})",
      R"({"cmd":"status","cmd":"engage"})",
      std::string(3000, '[') + std::string(3000, ']'),
      R"({"cmd":"status","id":")" + std::string(3000, 'x') + "\"}",
      "{\"cmd\":\"st\xff\xfe\"}",
      "{\"cmd\":\"status\",\"id\":\"\xed\xa0\x80\"}",
      "{\"cmd\":\"sta\0tus\"}"s,
      "\0\0\0"s,
      R"({"cmd":"\u001b[2J\u0000"})",
      R"({"cmd":"record-start","file":"../../etc/x"})",
  };
  for (const std::string& line : lines) {
    SCOPED_TRACE(printable_text(line, 80));
    test::ControlClient c(cfg.socket_path);
    const auto raw = c.request(line);
    ASSERT_TRUE(raw.has_value()) << "no reply";
    const json r = json::parse(*raw);
    EXPECT_EQ(r["ok"], false) << *raw;
    EXPECT_FALSE(r.value("error", "").empty());
    test::ControlClient next(cfg.socket_path);
    EXPECT_EQ(ask(next, R"({"cmd":"status","id":1})")["ok"], true);
  }
  EXPECT_EQ(loop.received(), 0);
  EXPECT_EQ(server.stats().errors, lines.size());
}

TEST(ControlServer, AThrowingStatusSourceFailsOnlyThatRequest) {
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  std::atomic<bool> fail{true};
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, [&fail] {
    if (fail.load()) {
      throw std::runtime_error("status source broke");
    }
    return json{{"log", {{"dropped", 0}}}};
  });
  server.start();
  test::ControlClient c(cfg.socket_path);
  const json r = ask(c, R"({"cmd":"status","id":3})");
  EXPECT_EQ(r["ok"], false);
  EXPECT_EQ(r["error"], "internal error serving the request: status source broke");
  fail = false;
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
}

TEST(ControlServer, ClientsThatLeaveBeforeTheirReplyDoNotKillTheServer) {
  // Writing to a closed peer raises SIGPIPE unless the write says MSG_NOSIGNAL; with the default
  // action this test process would die.
  const auto previous = std::signal(SIGPIPE, SIG_DFL);
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  for (int i = 0; i < 50; ++i) {
    test::ControlClient gone(cfg.socket_path);
    gone.send_raw(R"({"cmd":"status"})"
                  "\n"
                  R"({"cmd":"set-scale","k":2})"
                  "\n");
  }  // closed without reading: the status and the acknowledgement go to closed sockets
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  test::ControlClient c(cfg.socket_path);
  EXPECT_EQ(ask(c, R"({"cmd":"status"})")["ok"], true);
  // Some arrive while 16 closed ones still wait to be reaped: refused, also to a closed socket.
  EXPECT_EQ(server.stats().connections + server.stats().rejected_clients, 51U);
  server.stop();
  (void)std::signal(SIGPIPE, previous);
}

TEST(ControlServer, AFloodBehindAPendingCommandIsBoundedAndAnsweredInOrder) {
  FakeLoop loop(/*ack=*/false);
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  cfg.ack_timeout = std::chrono::milliseconds(300);
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  test::ControlClient c(cfg.socket_path);
  std::string flood = std::string(R"({"cmd":"engage"})") + "\n";
  for (int i = 0; i < 100; ++i) {
    flood += std::string(R"({"cmd":"status"})") + "\n";
  }
  c.send_raw(flood);
  // The engage's reply, the 64 requests queued behind it, then why the connection closes.
  const json first = json::parse(c.read_line().value());
  EXPECT_NE(first.value("error", "").find("took 'engage' but reported no outcome"),
            std::string::npos)
      << first.dump();
  for (int i = 0; i < 64; ++i) {
    const auto r = c.read_line();
    ASSERT_TRUE(r.has_value()) << i;
    EXPECT_EQ(json::parse(*r)["cmd"], "status");
  }
  const auto r = c.read_line();
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->find("more than 64 requests sent while a command is pending"), std::string::npos)
      << *r;
  EXPECT_FALSE(c.read_line(500).has_value());  // closed
  test::ControlClient other(cfg.socket_path);
  EXPECT_EQ(ask(other, R"({"cmd":"status"})")["ok"], true);
}

TEST(ControlServer, RecordingNamesStayInTheRecordingDirectory) {
  FakeLoop loop;
  const fs::path base = fs::temp_directory_path() / ("teleop-ctl-conf-" + std::to_string(getpid()));
  const fs::path dir = base / "rec";
  fs::remove_all(base);
  fs::create_directories(dir);
  Recorder recorder({dir.string()});
  ControlServerConfig cfg;
  cfg.socket_path = socket_path();
  ControlServer server(cfg, loop.commands(), loop.status(), &recorder);
  server.start();
  test::ControlClient c(cfg.socket_path);
  const std::vector<std::string> names{
      R"("../escaped.csv")", "\"" + (base / "abs.csv").string() + "\"",
      R"(".hidden")",        R"("a\nb.csv")",
      R"("x\u001b.csv")",    R"("-x.csv")"};
  for (const std::string& name : names) {
    const json r = ask(c, R"({"cmd":"record-start","file":)" + name + "}");
    EXPECT_EQ(r["ok"], false) << name;
    EXPECT_NE(r.value("error", "").find("allowed: a plain file name in the recording directory"),
              std::string::npos)
        << r.dump();
  }
  EXPECT_FALSE(recorder.active());
  EXPECT_FALSE(fs::exists(base / "escaped.csv"));
  EXPECT_FALSE(fs::exists(base / "abs.csv"));
  EXPECT_TRUE(fs::is_empty(dir));
  const json ok = ask(c, R"({"cmd":"record-start","file":"run-01.csv"})");
  EXPECT_EQ(ok["ok"], true) << ok.dump();
  EXPECT_EQ(ok["path"], (dir / "run-01.csv").string());
  (void)recorder.stop();
  fs::remove_all(base);
}

}  // namespace
}  // namespace teleop::daemon
