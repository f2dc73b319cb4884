// DaemonRunner, the wiring main() uses: a whole run in simulated time on the default configuration
// (start-up, the cycle, shutdown, the summary), and a start-up that fails.
#include "teleop/daemon/daemon_runner.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "app_rig.hpp"

namespace teleop::daemon::test {
namespace {

/// The number after `key` in `text` (e.g. "loop " -> cycles), or -1.
long long number_after(const std::string& text, const std::string& key) {
  const auto pos = text.find(key);
  if (pos == std::string::npos) {
    return -1;
  }
  long long value = -1;
  return std::sscanf(text.c_str() + pos + key.size(), "%lld", &value) == 1 ? value : -1;
}

TEST(DaemonRunner, ASimulatedRunStartsFollowsStopsAndPrintsTheSummary) {
  DaemonConfig cfg = default_config();
  cfg.control_socket.enabled = false;
  RunOptions options;
  options.sim_time = true;
  options.duration_s = 1.0;
  std::ostringstream out;
  std::ostringstream err;
  const int rc = DaemonRunner(cfg, options, out, err).run();
  const std::string text = out.str();
  EXPECT_EQ(rc, 0) << err.str() << text;
  EXPECT_TRUE(err.str().empty()) << err.str();
  // 1 s at the default 1 kHz: the loop ran its 1000 cycles (one more for the last wake-up at most).
  const long long cycles = number_after(text, "summary: loop ");
  EXPECT_GE(cycles, 1000) << text;
  EXPECT_LE(cycles, 1001) << text;
  EXPECT_EQ(number_after(text, "overruns "), 0) << text;
  EXPECT_EQ(number_after(text, "faults "), 0) << text;
  EXPECT_GE(number_after(text, "engagements "), 1) << text;
  EXPECT_NE(text.find("final state stopped"), std::string::npos) << text;
  EXPECT_NE(text.find("summary: watchdog:"), std::string::npos) << text;
}

TEST(DaemonRunner, AStartUpThatFailsStopsWhatStartedAndEndsWithExitCodeOneAndTheReason) {
  DaemonConfig cfg = default_config();
  cfg.control_socket.enabled = false;
  cfg.master.hal.backend = hal::MasterBackend::kReplay;
  cfg.master.hal.replay.path = "/nonexistent/teleopd-runner-test.csv";
  RunOptions options;
  options.sim_time = true;
  options.duration_s = 1.0;
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(DaemonRunner(cfg, options, out, err).run(), 1);
  EXPECT_NE(err.str().find("teleopd: start-up failed:"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("teleopd-runner-test.csv"), std::string::npos) << err.str();
  // The shutdown still ran (nothing followed, no cycle) and the summary says how it ended.
  EXPECT_EQ(number_after(out.str(), "summary: loop "), 0) << out.str();
  EXPECT_EQ(number_after(out.str(), "engagements "), 0) << out.str();
  EXPECT_NE(out.str().find("final state stopped"), std::string::npos) << out.str();
}

}  // namespace
}  // namespace teleop::daemon::test
