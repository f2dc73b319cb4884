// Logging losses and the rate-limit key: events the queue dropped and lines the async logger
// overwrote are counted live and get a line naming how many, at most once a second; the same
// message about six drives passes six times, about one drive it is limited.
#include <gtest/gtest.h>
#include <spdlog/logger.h>

#include <memory>
#include <string>
#include <vector>

#include "log_capture_sink.hpp"
#include "teleop/daemon/exchange/event_queue.hpp"
#include "teleop/daemon/services/log_rate_limiter.hpp"
#include "teleop/daemon/services/log_service.hpp"

namespace teleop::daemon {
namespace {

using log_test::CaptureSink;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;

/// A heartbeat timeout of `node` (drive index `drive`) as TeleopApp emits it: {0} node, {1} ms
/// since the last heartbeat (different each time), {2} the limit, {3} the NMT state.
EventRecord heartbeat_timeout(int node, std::int64_t t_ns, double since_ms) {
  return make_event(EventCode::kHeartbeatLost, Severity::kError, t_ns, "heartbeat timeout", node,
                    since_ms, 150.0, 0.0);
}

std::size_t count_containing(const std::vector<std::string>& lines, const std::string& part) {
  std::size_t n = 0;
  for (const auto& l : lines) {
    n += l.find(part) != std::string::npos ? 1U : 0U;
  }
  return n;
}

TEST(RateLimitKey, TheNodeAndDriveAreInTheKey) {
  const EventRecord a = heartbeat_timeout(1, 0, 151.0);
  const EventRecord a_later = heartbeat_timeout(1, 5 * kMs, 156.2);  // same drive, other figure
  const EventRecord b = heartbeat_timeout(2, 0, 151.0);
  EXPECT_EQ(rate_limit_key(a), rate_limit_key(a_later));
  EXPECT_NE(rate_limit_key(a), rate_limit_key(b));
  // Drive faults: node {0} and drive index {3}; the same node id on two buses is two drives.
  const auto fault = [](int node, int drive) {
    return make_event(EventCode::kDriveFault, Severity::kError, 0, "fault", node, 0x0218, 0, drive);
  };
  EXPECT_NE(rate_limit_key(fault(3, 2)), rate_limit_key(fault(3, 5)));
  EXPECT_NE(rate_limit_key(fault(3, 2)), rate_limit_key(fault(4, 2)));
  EXPECT_EQ(rate_limit_key(fault(3, 2)), rate_limit_key(fault(3, 2)));
  EXPECT_EQ(rate_limit_subject(fault(3, 2)), "node 3, drive 2");
  EXPECT_EQ(rate_limit_subject(a), "node 1");
  EXPECT_EQ(rate_limit_subject(
                make_event(EventCode::kTipLimited, Severity::kWarning, 0, "upper limit", 4.0)),
            "joint 4");
  // Codes without a subject: code + text, as before (an overrun's cycle number is no subject).
  const auto overrun = [](double cycle) {
    return make_event(EventCode::kOverrun, Severity::kWarning, 0, {}, cycle, 1500, 1000, 1);
  };
  EXPECT_EQ(rate_limit_key(overrun(1)), rate_limit_key(overrun(2)));
  EXPECT_EQ(rate_limit_subject(overrun(1)), "");
}

TEST(LogService, SixDrivesTimingOutInOneSecondAllReachTheJournal) {
  auto sink = std::make_shared<CaptureSink>();
  LogConfig config;
  config.rate_limit = {1000 * kMs, 1};  // the strictest limit: one line per key and second
  LogService log(config, sink);
  for (int node = 1; node <= 6; ++node) {
    log.events().push(heartbeat_timeout(node, node * 10 * kMs, 150.0 + node));
  }
  // Drive 3 again, four times in the same second: limited to its one line, then summarised.
  for (int i = 0; i < 4; ++i) {
    log.events().push(heartbeat_timeout(3, (100 + i) * kMs, 200.0 + i));
  }
  log.drain_once(200 * kMs);
  log.stop();
  ASSERT_TRUE(sink->wait_for(7));
  const auto lines = sink->lines();
  for (int node = 1; node <= 6; ++node) {
    EXPECT_EQ(count_containing(lines, "drive " + std::to_string(node) + ": heartbeat timeout"), 1U)
        << "node " << node;
  }
  EXPECT_EQ(count_containing(lines,
                             "last message (heartbeat-lost, node 3: heartbeat timeout) "
                             "repeated 4 times"),
            1U);
  EXPECT_EQ(lines.size(), 7U);
  EXPECT_EQ(log.stats().events_suppressed, 4U);
}

TEST(LogService, EventQueueDropsAreReportedAtTheTimeAtMostOnceASecond) {
  auto sink = std::make_shared<CaptureSink>();
  LogConfig config;
  config.rate_limit.window_ns = 0;
  config.level = Severity::kWarning;  // the filler events below are info: only the reports show
  LogService log(config, sink);
  const auto flood = [&log](int n) {
    for (int i = 0; i < n; ++i) {
      (void)log.events().emit(EventCode::kGeneric, Severity::kInfo, i, "filler");
    }
  };
  flood(static_cast<int>(EventQueue::kCapacity) + 10);
  EXPECT_EQ(log.stats().events_dropped, 10U);  // counted live, before any stop
  log.drain_once(0);
  log.report_losses(5 * kS);  // the first loss is said at once
  log.flush();
  ASSERT_TRUE(sink->wait_for(1));
  EXPECT_EQ(sink->lines().back(),
            "log: 10 events dropped (the loop's event queue was full; 10 in all)");
  flood(static_cast<int>(EventQueue::kCapacity) + 7);
  log.drain_once(0);
  log.report_losses(5 * kS + 500 * kMs);  // within the second: held back, not lost
  log.flush();
  EXPECT_EQ(sink->lines().size(), 1U);
  flood(static_cast<int>(EventQueue::kCapacity) + 3);
  log.report_losses(6 * kS);
  log.flush();
  ASSERT_TRUE(sink->wait_for(2));
  EXPECT_EQ(sink->lines().back(),
            "log: 10 events dropped (the loop's event queue was full; 20 in all)");
  log.report_losses(8 * kS);  // nothing new: no line
  log.stop();
  EXPECT_EQ(sink->lines().size(), 2U);
  EXPECT_EQ(log.stats().loss_reports, 2U);
}

TEST(LogService, LinesTheAsyncQueueOverwroteAreCountedAndReported) {
  auto sink = std::make_shared<CaptureSink>(true);  // a journal that does not keep up
  LogConfig config;
  config.queue_lines = 16;
  LogService log(config, sink);
  log.logger().info("first");  // taken by the logger thread, held in the sink
  ASSERT_TRUE(sink->wait_held());
  for (int i = 0; i < 16 + 25; ++i) {
    log.logger().info("line {}", i);  // 16 fit; the oldest 25 are overwritten
  }
  EXPECT_EQ(log.stats().lines_lost, 25U);
  sink->release();
  ASSERT_TRUE(sink->wait_for(1 + 16));  // drained: a flush now overwrites nothing
  log.flush();
  log.report_losses(1 * kS);
  log.stop();
  const auto lines = sink->lines();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(count_containing(lines,
                             "log: 25 log lines lost (the log queue was full and "
                             "overwrote its oldest lines"),
            1U)
      << lines.back();
  EXPECT_EQ(count_containing(lines, "; 25 in all)"), 1U);
  EXPECT_EQ(count_containing(lines, "line 40"), 1U);  // the newest lines were kept
  EXPECT_EQ(count_containing(lines, "line 0"), 0U);
}

}  // namespace
}  // namespace teleop::daemon
