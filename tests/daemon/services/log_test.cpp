// Logging: allocation-free push from the loop side, drop counting, rate-limit numbers, formatting.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "log_capture_sink.hpp"
#include "teleop/daemon/config/config_error.hpp"
#include "teleop/daemon/exchange/event_queue.hpp"
#include "teleop/daemon/services/log_rate_limiter.hpp"
#include "teleop/daemon/services/log_service.hpp"

namespace teleop::daemon {
namespace {

constexpr std::int64_t kMs = 1'000'000;

using log_test::CaptureSink;

TEST(EventQueue, PushIsAllocationFreeAndDropsAreCounted) {
  auto queue = std::make_unique<EventQueue>();
  std::uint64_t pushed = 0;
  std::uint64_t refused = 0;
  {
    teleop::test::AllocationScope scope;
    for (std::size_t i = 0; i < EventQueue::kCapacity + 100; ++i) {
      if (queue->emit(EventCode::kOverrun, Severity::kWarning, static_cast<std::int64_t>(i) * kMs,
                      "a text that is certainly longer than the forty-eight byte buffer", 1.0, 2.0,
                      3.0, 4.0)) {
        ++pushed;
      } else {
        ++refused;
      }
    }
    EXPECT_EQ(scope.allocations(), 0U);
  }
  EXPECT_EQ(pushed, EventQueue::kCapacity);
  EXPECT_EQ(refused, 100U);
  EXPECT_EQ(queue->dropped(), 100U);
  EventRecord out;
  ASSERT_TRUE(queue->pop(out));
  EXPECT_EQ(out.code, EventCode::kOverrun);
  EXPECT_EQ(event_text(out).size(), kEventTextBytes - 1);  // truncated, NUL-terminated
  EXPECT_EQ(out.args[3], 4.0);
}

TEST(EventFormat, TemplatesUseArgumentsTextAndHex) {
  EXPECT_EQ(format_event(make_event(EventCode::kDriveFault, Severity::kError, 0, "(following)", 3.0,
                                    0x0218, 0.0, 0.0)),
            "drive 3: fault, statusword 0x218 (following)");
  EXPECT_EQ(format_event(make_event(EventCode::kOverrun, Severity::kWarning, 0, {}, 12.0, 1250.5,
                                    1000.0, 2.0)),
            "overrun: cycle 12 took 1250.5 us (period 1000 us), 2 consecutive");
  EXPECT_EQ(
      format_event(make_event(EventCode::kStateChange, Severity::kInfo, 0, "ready -> following")),
      "state ready -> following");
  // Every code has a template that formats without error.
  for (int c = 0; c < static_cast<int>(EventCode::kCount); ++c) {
    const auto text = format_event(make_event(static_cast<EventCode>(c), Severity::kInfo, 0, "x"));
    EXPECT_EQ(text.find("bad template"), std::string::npos) << text;
  }
}

TEST(RateLimiter, BurstPassesThenCountsAndSummarises) {
  RateLimiter limiter({1000 * kMs, 3});
  int passed = 0;
  // 100 events of one key in 0.99 s: 3 pass, 97 are held back.
  for (int i = 0; i < 100; ++i) {
    const auto v = limiter.admit(42, static_cast<std::int64_t>(i) * 10 * kMs);
    passed += v.pass ? 1 : 0;
    EXPECT_EQ(v.summary.suppressed, 0U);
  }
  EXPECT_EQ(passed, 3);
  EXPECT_EQ(limiter.suppressed_total(), 97U);
  // Another key is independent.
  EXPECT_TRUE(limiter.admit(7, 500 * kMs).pass);
  // Nothing expired before the window ends...
  RateLimitSummary s;
  EXPECT_FALSE(limiter.next_expired(999 * kMs, s));
  // ...the next event of key 42 after the window carries the summary and passes.
  const auto v = limiter.admit(42, 1000 * kMs);
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.summary.key, 42U);
  EXPECT_EQ(v.summary.suppressed, 97U);
  // Key 7 had nothing suppressed: no summary when its window ends.
  EXPECT_FALSE(limiter.next_expired(1600 * kMs, s));
}

TEST(RateLimiter, ExpiredWindowReportsWithoutNewEvent) {
  RateLimiter limiter({100 * kMs, 1});
  for (int i = 0; i < 10; ++i) {
    (void)limiter.admit(1, i * kMs);
  }
  RateLimitSummary s;
  EXPECT_FALSE(limiter.next_expired(50 * kMs, s));
  ASSERT_TRUE(limiter.next_expired(100 * kMs, s));
  EXPECT_EQ(s.key, 1U);
  EXPECT_EQ(s.suppressed, 9U);
  EXPECT_FALSE(limiter.next_expired(100 * kMs, s));
}

TEST(RateLimiter, FullTableEvictsOldestAndReportsIt) {
  RateLimiter limiter({1000 * kMs, 1});
  (void)limiter.admit(1000, 0);
  (void)limiter.admit(1000, 1);  // suppressed
  for (std::uint64_t k = 0; k < RateLimiter::kSlots - 1; ++k) {
    (void)limiter.admit(k, 10 * kMs);
  }
  const auto v = limiter.admit(5000, 20 * kMs);  // table full: key 1000 is evicted
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.summary.key, 1000U);
  EXPECT_EQ(v.summary.suppressed, 1U);
}

TEST(LogService, DrainsFormatsAndRateLimitsThroughSpdlog) {
  auto sink = std::make_shared<CaptureSink>();
  LogConfig config;
  config.rate_limit = {1000 * kMs, 2};
  LogService log(config, sink);
  // 50 overruns with the same text in 0.5 s of loop time, one state change.
  for (int i = 0; i < 50; ++i) {
    log.events().emit(EventCode::kOverrun, Severity::kWarning, i * 10 * kMs, {}, i, 1500, 1000, 1);
  }
  log.events().emit(EventCode::kStateChange, Severity::kInfo, 600 * kMs, "ready -> fault");
  log.drain_once(600 * kMs);
  log.stop();  // writes the pending summary
  ASSERT_TRUE(sink->wait_for(4));
  const auto lines = sink->lines();
  ASSERT_EQ(lines.size(), 4U);
  EXPECT_EQ(lines[0], "[t=0.000 s] overrun: cycle 0 took 1500 us (period 1000 us), 1 consecutive");
  EXPECT_EQ(lines[1], "[t=0.010 s] overrun: cycle 1 took 1500 us (period 1000 us), 1 consecutive");
  EXPECT_EQ(lines[2], "[t=0.600 s] state ready -> fault");
  EXPECT_EQ(lines[3], "last message (overrun: ) repeated 48 times in 1.0 s (rate limited)");
  const LogStats st = log.stats();
  EXPECT_EQ(st.events_logged, 3U);
  EXPECT_EQ(st.events_suppressed, 48U);
  EXPECT_EQ(st.summaries, 1U);
  EXPECT_EQ(st.events_dropped, 0U);
}

TEST(LogService, ThreadDrainsConcurrentProducerAndFiltersLevel) {
  auto sink = std::make_shared<CaptureSink>();
  LogConfig config;
  config.level = Severity::kWarning;
  config.rate_limit.window_ns = 0;  // no limiting
  config.drain_period = std::chrono::milliseconds(1);
  LogService log(config, sink);
  log.start();
  std::uint64_t pushed = 0;
  for (int i = 0; i < 2000; ++i) {
    const Severity sev = (i % 2 == 0) ? Severity::kWarning : Severity::kDebug;
    while (log.events().size_approx() >= EventQueue::kCapacity) {
      std::this_thread::yield();  // pace the producer: this test is about draining, not drops
    }
    pushed += log.events().emit(EventCode::kMasterStale, sev, i * kMs, {}, i, 20) ? 1U : 0U;
  }
  log.stop();
  ASSERT_TRUE(sink->wait_for(1000));
  EXPECT_EQ(pushed, 2000U);
  EXPECT_EQ(log.stats().events_dropped, 0U);
  EXPECT_EQ(sink->lines().size(), 1000U);  // debug events filtered by level
  EXPECT_EQ(sink->lines().back(), "[t=1.998 s] master sample stale for 1998.0 ms (limit 20 ms)");
}

TEST(LogService, ParsesSeverityNamesAndRejectsOthers) {
  EXPECT_EQ(parse_severity("warning"), Severity::kWarning);
  EXPECT_EQ(parse_severity("debug"), Severity::kDebug);
  try {
    (void)parse_severity("verbose");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("allowed: debug, info, warning, error, critical"),
              std::string::npos);
  }
}

TEST(LogService, JournalDetectionNeedsMatchingStream) {
  ::setenv("JOURNAL_STREAM", "1:2", 1);  // NOLINT(concurrency-mt-unsafe)
  EXPECT_FALSE(stderr_is_journal());
  ::unsetenv("JOURNAL_STREAM");  // NOLINT(concurrency-mt-unsafe)
  EXPECT_FALSE(stderr_is_journal());
}

}  // namespace
}  // namespace teleop::daemon
