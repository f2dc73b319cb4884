// teleopctl (the real binary) against a ControlServer and a fake loop end.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "fake_loop.hpp"
#include "recorder_helpers.hpp"
#include "teleop/daemon/services/control_server.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

struct CtlRun {
  int status{-1};
  std::string out;  // stdout and stderr
};

CtlRun teleopctl(const std::string& args) {
  const std::string cmd = std::string(TELEOPCTL_PATH) + " " + args + " 2>&1";
  CtlRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) {
    return r;
  }
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) {
    r.out.append(buf.data(), n);
  }
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// Runs teleopctl with its standard output a pipe whose reader has already gone (as in
/// `teleopctl status | head -c 10` once head has exited) and SIGPIPE at its default action, as a
/// shell leaves it. `out` gets its standard error.
CtlRun teleopctl_into_closed_pipe(const std::vector<std::string>& args) {
  CtlRun r;
  std::array<int, 2> out{};
  std::array<int, 2> err{};
  if (::pipe(out.data()) != 0 || ::pipe(err.data()) != 0) {
    return r;
  }
  ::close(out[0]);  // no reader, before the child exists: every write fails
  const pid_t pid = ::fork();
  if (pid == 0) {
    (void)std::signal(SIGPIPE, SIG_DFL);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::close(err[0]);
    std::vector<char*> argv;
    std::string path = TELEOPCTL_PATH;
    argv.push_back(path.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    ::execv(path.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  std::array<char, 4096> buf{};
  ssize_t n = 0;
  while ((n = ::read(err[0], buf.data(), buf.size())) > 0) {
    r.out.append(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(err[0]);
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) {
    return r;
  }
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

class TeleopctlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cfg_.socket_path = (std::filesystem::temp_directory_path() /
                        ("teleopctl-" + std::to_string(::getpid()) + ".sock"))
                           .string();
    server_ = std::make_unique<ControlServer>(cfg_, loop_.commands(), loop_.status(), nullptr);
    server_->start();
  }
  std::string sock() const { return "--socket " + cfg_.socket_path; }
  FakeLoop loop_;
  ControlServerConfig cfg_;
  std::unique_ptr<ControlServer> server_;
};

TEST_F(TeleopctlTest, StatusHumanAndJson) {
  const CtlRun human = teleopctl(sock() + " status");
  EXPECT_EQ(human.status, 0) << human.out;
  EXPECT_NE(human.out.find("state:        ready"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("can0 52.5 %"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("compute     p50 / p99 / max 35.0 / 80.5 / 120.2 us"), std::string::npos)
      << human.out;
  EXPECT_NE(human.out.find("operation enabled"), std::string::npos);
  EXPECT_NE(human.out.find("rms 0.150 mm"), std::string::npos) << human.out;
  const CtlRun js = teleopctl(sock() + " --json status");
  EXPECT_EQ(js.status, 0);
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["status"]["drives"].size(), 6U);
}

TEST_F(TeleopctlTest, StatusShowsTheScaleOfEachAxis) {
  EXPECT_NE(teleopctl(sock() + " status").out.find("scale k:      [1, 1, 1]"), std::string::npos);
  EXPECT_EQ(teleopctl(sock() + " set-scale 2.5").status, 0);  // set-scale: uniform
  const CtlRun r = teleopctl(sock() + " status");
  EXPECT_NE(r.out.find("scale k:      [2.5, 2.5, 2.5]    clutch: out"), std::string::npos) << r.out;
}

TEST(TeleopctlScale, StatusShowsAVectorKAsConfigured) {
  FakeLoop loop(FakeLoop::Mode::kAck, {1.0, 2.0, 3.0});  // mapping.k: [1, 2, 3]
  ControlServerConfig cfg;
  cfg.socket_path = (std::filesystem::temp_directory_path() /
                     ("teleopctl-k-" + std::to_string(::getpid()) + ".sock"))
                        .string();
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  const CtlRun human = teleopctl("--socket " + cfg.socket_path + " status");
  EXPECT_EQ(human.status, 0) << human.out;
  EXPECT_NE(human.out.find("scale k:      [1, 2, 3]"), std::string::npos) << human.out;
  const CtlRun js = teleopctl("--socket " + cfg.socket_path + " --json status");
  EXPECT_EQ(nlohmann::json::parse(js.out)["status"]["scale_k"], nlohmann::json::array({1, 2, 3}));
}

TEST_F(TeleopctlTest, CommandsAndTheirExitStatus) {
  CtlRun r = teleopctl(sock() + " set-scale 3");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(loop_.last_value(), 3.0);
  r = teleopctl(sock() + " engage");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("engage: ok, state following"), std::string::npos) << r.out;
  r = teleopctl(sock() + " engage");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("engage failed: engage needs state ready (state following)"),
            std::string::npos)
      << r.out;
  r = teleopctl(sock() + " set-scale 1000");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("out of range"), std::string::npos) << r.out;
  r = teleopctl(sock() + " record stop");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("recording is not available"), std::string::npos) << r.out;
  EXPECT_EQ(loop_.received(), 3);
}

TEST_F(TeleopctlTest, AClosedOutputPipeIsExitStatusTwoNotSigpipe) {
  // Before: killed by SIGPIPE, status 141 (128 + 13), which is not a documented status.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--socket", cfg_.socket_path, "status"},
        std::vector<std::string>{"--socket", cfg_.socket_path, "--json", "status"},
        std::vector<std::string>{"--socket", cfg_.socket_path, "set-scale", "2"}}) {
    const CtlRun r = teleopctl_into_closed_pipe(args);
    EXPECT_EQ(r.status, 2) << args.back() << ": " << r.out;
    EXPECT_NE(r.out.find("teleopctl: cannot write the output: Broken pipe"), std::string::npos)
        << r.out;
  }
  // The daemon side is unaffected.
  EXPECT_EQ(teleopctl(sock() + " status").status, 0);
}

TEST_F(TeleopctlTest, RecordingNamesOutsideTheRuleAreRefused) {
  for (const char* name : {"../x.csv", "/tmp/x.csv", "'a b.csv'", ".x"}) {
    const CtlRun r = teleopctl(sock() + " record start " + name);
    EXPECT_EQ(r.status, 1) << name << ": " << r.out;
    EXPECT_NE(r.out.find("record-start failed: \"file\": recording name"), std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("allowed: a plain file name in the recording directory"),
              std::string::npos)
        << r.out;
  }
  EXPECT_EQ(loop_.received(), 0);
}

TEST_F(TeleopctlTest, FixtureCommandsBecomeTheirRequests) {
  CtlRun r =
      teleopctl(sock() + " fixture axis constrain 0.45 0.1 0.3 0.45 -0.1 0.2 --margin 0.002");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("fixture-axis: ok, state ready"), std::string::npos) << r.out;
  ControlCommand c = loop_.last_command();
  EXPECT_EQ(c.type, CommandType::kFixture);
  EXPECT_EQ(c.fixture.kind, FixtureChangeKind::kSetAxis);
  EXPECT_EQ(c.fixture.axis.mode, control::AxisMode::kConstrain);
  EXPECT_EQ(c.fixture.axis.entry_m, (std::array<double, 3>{0.45, 0.1, 0.3}));
  EXPECT_EQ(c.fixture.axis.target_m, (std::array<double, 3>{0.45, -0.1, 0.2}));
  EXPECT_DOUBLE_EQ(c.fixture.axis.depth_margin_m, 0.002);
  EXPECT_TRUE(c.fixture.axis.depth_stop);
  EXPECT_TRUE(c.fixture.axis.align_tool);
  r = teleopctl(sock() +
                " fixture axis guide 0 0 0.3 0 0 0.2 --guide 0.5 --no-depth-stop --no-align");
  EXPECT_EQ(r.status, 0) << r.out;
  c = loop_.last_command();
  EXPECT_EQ(c.fixture.axis.mode, control::AxisMode::kGuide);
  EXPECT_DOUBLE_EQ(c.fixture.axis.guide_factor, 0.5);
  EXPECT_FALSE(c.fixture.axis.depth_stop);
  EXPECT_FALSE(c.fixture.axis.align_tool);
  r = teleopctl(sock() + " fixture region sphere 0.4 0 0.25 0.02");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(loop_.last_command().fixture.region.shape, control::RegionShape::kSphere);
  EXPECT_DOUBLE_EQ(loop_.last_command().fixture.region.radius_m, 0.02);
  r = teleopctl(sock() + " fixture region box 0.3 -0.1 0 0.4 0.1 0.1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(loop_.last_command().fixture.region.b, (std::array<double, 3>{0.4, 0.1, 0.1}));
  r = teleopctl(sock() + " fixture region half-space 0 0 0.05 0 0 -1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(loop_.last_command().fixture.region.shape, control::RegionShape::kHalfSpace);
  r = teleopctl(sock() + " fixture list");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("axis:         guide, E [0, 0, 0.3] m -> T [0, 0, 0.2] m, no depth stop, "
                       "guide factor 0.5"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("regions:      3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0  sphere: centre [0.4, 0, 0.25] m, radius 20.000 mm"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1  box: [0.3, -0.1, 0] .. [0.4, 0.1, 0.1] m"), std::string::npos);
  EXPECT_NE(r.out.find("2  half_space: point [0, 0, 0.05] m, normal [0, 0, -1]"),
            std::string::npos);
  EXPECT_NE(teleopctl(sock() + " status").out.find("fixtures:     axis guide, 3 regions"),
            std::string::npos);
  r = teleopctl(sock() + " fixture clear regions");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(loop_.last_command().fixture.kind, FixtureChangeKind::kClearRegions);
  r = teleopctl(sock() + " fixture clear");
  EXPECT_EQ(loop_.last_command().fixture.kind, FixtureChangeKind::kClearAll);
  const nlohmann::json list = nlohmann::json::parse(teleopctl(sock() + " --json fixture list").out);
  EXPECT_EQ(list["fixtures"]["axis"]["mode"], "off");
  EXPECT_EQ(loop_.received(), 7);
}

TEST_F(TeleopctlTest, BadFixtureArgumentsAreNamedAndRefusalsAreExitStatusOne) {
  const std::vector<std::pair<std::string, std::string>> usage{
      {"fixture axis constrain 0 abc 0 0 0 0", "EY: 'abc' is not a number"},
      {"fixture axis constrain 0 0 0 0 0 nan", "TZ: 'nan' is not a number"},
      {"fixture axis guide 0 0 0", "TX: missing; fixture axis guide takes EX EY EZ TX TY TZ"},
      {"fixture axis insert 0 0 0 0 0 1", "MODE: insert not in {off,guide,constrain}"},
      {"fixture region sphere 1 2 3", "R: missing; fixture region sphere takes CX CY CZ R"},
      {"fixture region box 0 0 0 1 1 1 1", "too many numbers; fixture region box takes X0 Y0 Z0"},
      {"fixture region half-space 0 0 0 0 0 1e999", "NZ: '1e999' is not a number"},
      {"fixture region cone 0 0 0 1", "SHAPE: cone not in"},
      {"fixture clear both", "WHAT: both not in {axis,regions,all}"},
      {"fixture", "A subcommand is required"},
  };
  for (const auto& [args, expected] : usage) {
    const CtlRun r = teleopctl(sock() + " " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.status, 1) << args;  // a usage error, not the daemon's refusal
    EXPECT_NE(r.out.find(expected), std::string::npos) << args << ": " << r.out;
  }
  EXPECT_EQ(loop_.received(), 0);
  const CtlRun refused = teleopctl(sock() + " fixture axis constrain 0.1 0 0 0.1 0 0");
  EXPECT_EQ(refused.status, 1) << refused.out;
  EXPECT_NE(refused.out.find("fixture-axis failed: \"target_m\": '[0.1, 0, 0]' lies 0 m from the "
                             "entry point"),
            std::string::npos)
      << refused.out;
  ASSERT_EQ(teleopctl(sock() + " engage").status, 0);
  const CtlRun busy = teleopctl(sock() + " fixture clear");
  EXPECT_EQ(busy.status, 1);
  EXPECT_NE(busy.out.find("fixture-clear failed: fixture changes need the clutch out (state "
                          "following)"),
            std::string::npos)
      << busy.out;
}

TEST_F(TeleopctlTest, NoDaemonIsExitStatusTwoWithAHint) {
  const CtlRun r = teleopctl("--socket /tmp/teleopctl-nobody-here.sock status");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("is teleopd running?"), std::string::npos) << r.out;
  const CtlRun usage = teleopctl(sock() + " explode");
  EXPECT_NE(usage.status, 0);
}

/// Waits (bounded) until `rec` no longer records.
void wait_until_ended(const Recorder& rec) {
  for (int i = 0; i < 2000 && rec.status().active; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// Before: "recording:    off" for a capped or failed recording, the error not shown, and no
// journal counters at all.
TEST(TeleopctlStatus, ShowsTheRecordingStateItsErrorAndTheJournalLosses) {
  const auto dir = recorder_test::temp_dir();
  FakeLoop loop;
  ControlServerConfig cfg;
  cfg.socket_path = (dir / "ctl.sock").string();
  RecorderConfig rc{dir.string(), std::chrono::milliseconds(5)};
  rc.max_bytes = 4096;
  Recorder rec(rc);
  const auto extra = [] {
    return nlohmann::json{{"log",
                           {{"events_logged", 120},
                            {"events_suppressed", 7},
                            {"events_dropped", 3},
                            {"lines_lost", 25},
                            {"summaries", 2}}}};
  };
  ControlServer server(cfg, loop.commands(), loop.status(), &rec, extra);
  server.start();
  const std::string sock = "--socket " + cfg.socket_path;
  const std::string capped = rec.start("capped.csv");
  for (std::uint64_t i = 0; i < 100; ++i) {
    (void)rec.push(recorder_test::sample(i));
  }
  wait_until_ended(rec);
  CtlRun r = teleopctl(sock + " status");
  EXPECT_EQ(r.status, 0) << r.out;
  const RecorderStatus st = rec.status();
  EXPECT_NE(r.out.find("recording:    stopped: size cap 4096 bytes reached " + capped + " (" +
                       std::to_string(st.rows_written) + " rows, 0.0 MiB, 0 dropped)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("journal:      120 events logged, 7 suppressed (rate limit), 3 dropped "
                       "(event queue full), 25 lines lost (log queue overrun)"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(teleopctl(sock + " --json status").out);
  EXPECT_EQ(j["recording"]["state"], "stopped: size cap 4096 bytes reached");
  EXPECT_EQ(j["recording"]["bytes"], st.bytes);
  EXPECT_EQ(j["log"]["lines_lost"], 25);

  (void)rec.stop();
  rc.max_bytes = 0;
  Recorder failing(rc);
  ControlServerConfig cfg2;
  cfg2.socket_path = (dir / "ctl2.sock").string();
  ControlServer server2(cfg2, loop.commands(), loop.status(), &failing);
  server2.start();
  const std::string path = failing.start("full-disk.csv");
  {
    const recorder_test::FileSizeLimit limit(rlim_t{16} * 1024);
    ASSERT_TRUE(limit.ok());
    for (std::uint64_t i = 0; i < 1000; ++i) {
      (void)failing.push(recorder_test::sample(i));
    }
    wait_until_ended(failing);
  }
  r = teleopctl("--socket " + cfg2.socket_path + " status");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("recording:    failed: write to " + path + " failed: File too large " +
                       path + " ("),
            std::string::npos)
      << r.out;
  server2.stop();
  server.stop();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
